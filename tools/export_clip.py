#!/usr/bin/env python3
"""Export OpenCLIP ViT-B-32 (openai) for workzone's CLIP verifier (verifier.type: clip).

THIS SCRIPT DOES NOT RUN IN THE WORKZONE BUILD ENVIRONMENT: it needs PyTorch and open_clip, which are not
installed there (and no CLIP weights are shipped). Run it on a machine where you have them:

    python3 -m pip install torch open_clip_torch onnx          # CPU wheels are enough
    python3 tools/export_clip.py --out models/clip             # downloads the openai weights once
    # optional check of the exported encoder against PyTorch (needs onnxruntime):
    python3 -m pip install onnxruntime && python3 tools/export_clip.py --out models/clip --check

It writes two files, the ones verifier.clip.image_encoder and verifier.clip.text_embeddings point to:

  clip_vitb32_image.onnx   image encoder: input "image" [batch, 3, 224, 224] float32 (CLIP-normalised RGB,
                           which workzone computes itself: short side to 224 bicubic, centre crop, CLIP
                           mean/std), output "embedding" [batch, 512] (not normalised; workzone normalises)
  clip_text_embeddings.json {"dim": 512, "model": ..., "positive": [{"prompt", "embedding"}...],
                           "negative": [...]}; workzone L2-normalises each prompt embedding, averages each
                           side and renormalises (the reference's PerCueVerifier does the same)

Prompt sets (--prompts), from ../shared/docs/reference-implementation.md sections 1.5-1.6 and the paper:
  reference  the reference CLI/Streamlit defaults (one positive, one negative prompt)      [default]
  jetson     the reference's configs/jetson_config.yaml prompts
  paper      the paper's C_CLIP target "active construction site" (use with score: cosine), with the
             reference CLI negative so score: sigmoid_diff also works
--positive / --negative (repeatable) replace the chosen set's prompts.

Then, in the workzone YAML config:
    verifier:
      type: clip
      every_n_frames: 3
      clip:
        image_encoder: models/clip/clip_vitb32_image.onnx
        text_embeddings: models/clip/clip_text_embeddings.json
        score: sigmoid_diff        # or cosine (the paper's score); k: 3 as the reference
"""
import argparse
import json
import pathlib
import sys

PROMPT_SETS = {
    "reference": {
        "positive": ["a road work zone with traffic cones, barriers, workers, construction signs"],
        "negative": ["a normal road with no construction and no work zone"],
    },
    "jetson": {
        "positive": ["driving through a road construction work zone with orange barrels, traffic cones, "
                     "concrete barriers, lane closure signs, and construction workers"],
        "negative": ["driving on a clear normal road or highway with regular traffic, no construction, "
                     "no orange cones, no work zone barriers"],
    },
    "paper": {
        "positive": ["active construction site"],
        "negative": ["a normal road with no construction and no work zone"],
    },
}

MODEL = "ViT-B-32"
PRETRAINED = "openai"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=pathlib.Path, help="output folder")
    parser.add_argument("--prompts", choices=sorted(PROMPT_SETS), default="reference")
    parser.add_argument("--positive", action="append", help="a positive prompt (repeatable)")
    parser.add_argument("--negative", action="append", help="a negative prompt (repeatable)")
    parser.add_argument("--opset", type=int, default=17)
    parser.add_argument("--check", action="store_true", help="compare the ONNX encoder with PyTorch")
    args = parser.parse_args()

    try:
        import open_clip
        import torch
    except ImportError as e:
        sys.exit(f"export_clip.py needs torch and open_clip ({e}); see the header of this file")

    args.out.mkdir(parents=True, exist_ok=True)
    model, _, preprocess = open_clip.create_model_and_transforms(MODEL, pretrained=PRETRAINED)
    model.eval()
    tokenizer = open_clip.get_tokenizer(MODEL)

    class ImageEncoder(torch.nn.Module):
        def __init__(self, clip_model):
            super().__init__()
            self.clip_model = clip_model

        def forward(self, image):
            return self.clip_model.encode_image(image)

    encoder_path = args.out / "clip_vitb32_image.onnx"
    dummy = torch.randn(1, 3, 224, 224)
    with torch.no_grad():
        torch.onnx.export(ImageEncoder(model), dummy, str(encoder_path), input_names=["image"],
                          output_names=["embedding"], opset_version=args.opset,
                          dynamic_axes={"image": {0: "batch"}, "embedding": {0: "batch"}})
    print(f"wrote {encoder_path}")

    prompts = dict(PROMPT_SETS[args.prompts])
    if args.positive:
        prompts["positive"] = args.positive
    if args.negative:
        prompts["negative"] = args.negative
    with torch.no_grad():
        sides = {}
        for side, texts in prompts.items():
            emb = model.encode_text(tokenizer(texts)).float()
            sides[side] = [{"prompt": t, "embedding": [float(x) for x in e]} for t, e in zip(texts, emb)]
    dim = len(sides["positive"][0]["embedding"])
    text_path = args.out / "clip_text_embeddings.json"
    text_path.write_text(json.dumps({"dim": dim, "model": f"{MODEL}/{PRETRAINED}", "prompt_set": args.prompts,
                                     "positive": sides["positive"], "negative": sides["negative"]}))
    print(f"wrote {text_path} (dim {dim}, {len(prompts['positive'])} positive, "
          f"{len(prompts['negative'])} negative prompts)")

    if args.check:
        import numpy as np
        import onnxruntime as ort
        session = ort.InferenceSession(str(encoder_path), providers=["CPUExecutionProvider"])
        x = torch.randn(2, 3, 224, 224)
        with torch.no_grad():
            want = model.encode_image(x).numpy()
        got = session.run(None, {"image": x.numpy()})[0]
        print(f"ONNX vs PyTorch image embeddings: max abs diff {np.abs(got - want).max():.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

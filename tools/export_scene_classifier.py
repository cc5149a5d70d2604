#!/usr/bin/env python3
"""Export a torchvision ResNet-18 scene-context classifier (highway / urban / suburban) for workzone.

THIS SCRIPT DOES NOT RUN IN THE WORKZONE BUILD ENVIRONMENT: it needs PyTorch and torchvision, which are not
installed there (and no classifier weights are shipped). Run it where you have them and the weights, e.g.
the reference's weights/scene_context_classifier.pt (ResNet18 with fc -> Linear(512, 3), a bare state_dict
or {"model_state_dict": ...}):

    python3 -m pip install torch torchvision onnx
    python3 tools/export_scene_classifier.py --weights scene_context_classifier.pt --out models/scene

It writes scene_resnet18.onnx (input "input" [1, 3, 224, 224] float32, ImageNet-normalised RGB; output
"logits" [1, N]) and scene_names.txt (one label per line, in logit order). The reference's inference order is
highway, urban, suburban (--labels); a model trained with torchvision's ImageFolder uses the alphabetical
folder order highway, suburban, urban, so pass that for such a model.

Then, in the workzone YAML config:
    scene_context:
      enabled: true
      model: models/scene/scene_resnet18.onnx
      names: models/scene/scene_names.txt
      resize: squash        # the reference trained and ran its classifier on Resize((224, 224))
      presets:
        highway: {state_machine: {entry_threshold: 0.6, exit_threshold: 0.4}}
"""
import argparse
import pathlib
import sys


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--weights", required=True, type=pathlib.Path)
    parser.add_argument("--out", required=True, type=pathlib.Path)
    parser.add_argument("--labels", default="highway,urban,suburban", help="comma-separated, in logit order")
    args = parser.parse_args()
    try:
        import torch
        import torchvision
    except ImportError as e:
        sys.exit(f"export_scene_classifier.py needs torch and torchvision ({e}); see the header of this file")

    labels = [l.strip() for l in args.labels.split(",") if l.strip()]
    model = torchvision.models.resnet18(weights=None)
    model.fc = torch.nn.Linear(model.fc.in_features, len(labels))
    state = torch.load(args.weights, map_location="cpu")
    if isinstance(state, dict) and "model_state_dict" in state:
        state = state["model_state_dict"]
    model.load_state_dict(state)
    model.eval()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "scene_resnet18.onnx"
    with torch.no_grad():
        torch.onnx.export(model, torch.randn(1, 3, 224, 224), str(path), input_names=["input"],
                          output_names=["logits"], opset_version=17)
    (args.out / "scene_names.txt").write_text("".join(l + "\n" for l in labels))
    print(f"wrote {path} and {args.out / 'scene_names.txt'} ({', '.join(labels)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

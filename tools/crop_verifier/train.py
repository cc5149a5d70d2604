#!/usr/bin/python3
"""Trains the learned crop verifier and exports it to ONNX (Debian python3-torch on the CPU).

  train.py [--out models/crop_verifier] [--folds] [--seed 1] [--epochs 14]

Writes <out>/crop_verifier.onnx (all labelled material) and, with --folds, <out>/folds/<clip>.onnx: one
model per shared clip trained without that clip's crops, for leave-one-clip-out evaluation (cv.py).
Crops are re-cut from ../shared (nothing from it is stored); the labels are tests/data/labels/crops.jsonl.
Reproducible from --seed on the same machine (single-threaded data order, deterministic kernels).
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
import dataset  # noqa: E402

MEAN = 0.5
STD = 0.25
# Background is the most varied class (foliage, brick, cars, lights, signs): it gets this many times the
# per-class quota of every epoch.
BACKGROUND_SHARE = 3


def build_model(torch):
    nn = torch.nn

    class CropNet(nn.Module):
        def __init__(self):
            super().__init__()

            def block(i, o):
                return nn.Sequential(nn.Conv2d(i, o, 3, padding=1, bias=False), nn.BatchNorm2d(o), nn.ReLU(),
                                     nn.MaxPool2d(2))

            self.features = nn.Sequential(block(3, 12), block(12, 24), block(24, 32), block(32, 48))
            self.head = nn.Sequential(nn.Linear(48 + common.NUM_FEATURES, 32), nn.ReLU(), nn.Dropout(0.2),
                                      nn.Linear(32, len(common.CLASSES)))

        def forward(self, crops, geometry):
            x = self.features(crops)
            x = x.mean(dim=(2, 3))
            return self.head(torch.cat([x, geometry], dim=1))

    return CropNet()


class Exported:
    """Wraps the net so the ONNX graph takes raw BGR 0-255 crops and returns probabilities."""

    def __new__(cls, torch, net):
        class Wrap(torch.nn.Module):
            def __init__(self):
                super().__init__()
                self.net = net

            def forward(self, crops, geometry):
                x = (crops / 255.0 - MEAN) / STD
                return torch.softmax(self.net(x, geometry), dim=1)

        return Wrap()


def augment(torch, x, rng):
    """x: float [B,3,32,32] in 0-255 BGR. Flips, brightness/contrast, channel gains, blur, noise."""
    b = x.shape[0]
    flip = torch.from_numpy(rng.random(b) < 0.5)
    x = torch.where(flip[:, None, None, None], x.flip(3), x)
    gain = torch.from_numpy(rng.uniform(0.6, 1.4, (b, 1, 1, 1)).astype(np.float32))
    chan = torch.from_numpy(rng.uniform(0.9, 1.1, (b, 3, 1, 1)).astype(np.float32))
    mean = x.mean(dim=(1, 2, 3), keepdim=True)
    contrast = torch.from_numpy(rng.uniform(0.7, 1.3, (b, 1, 1, 1)).astype(np.float32))
    x = ((x - mean) * contrast + mean) * gain * chan
    blur = torch.from_numpy(rng.random(b) < 0.3)
    k = torch.tensor([[1.0, 2.0, 1.0], [2.0, 4.0, 2.0], [1.0, 2.0, 1.0]]) / 16.0
    n = x.shape[-1]
    xb = torch.nn.functional.conv2d(x.reshape(-1, 1, n, n), k[None, None], padding=1).reshape(x.shape)
    x = torch.where(blur[:, None, None, None], xb, x)
    x = x + (torch.rand(x.shape) - 0.5) * float(rng.uniform(0, 12))
    return x.clamp(0, 255)


def epoch_sample(y, rng, per_class):
    """One epoch: up to per_class crops of each class, drawn afresh every epoch (the large classes,
    background and cones, are sub-sampled; the small ones are all taken)."""
    idx = []
    for c in range(len(common.CLASSES)):
        members = np.flatnonzero(y == c)
        cap = per_class * (BACKGROUND_SHARE if c == 0 else 1)
        if len(members) > cap:
            members = rng.choice(members, cap, replace=False)
        idx.append(members)
    idx = np.concatenate(idx)
    return idx[rng.permutation(len(idx))]


def train(torch, X, F, y, seed, epochs, log, per_class=2500):
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = build_model(torch)
    caps = np.array([per_class * (BACKGROUND_SHARE if c == 0 else 1) for c in range(len(common.CLASSES))])
    counts = np.minimum(np.bincount(y, minlength=len(common.CLASSES)), caps).astype(np.float64)
    # Inverse square-root frequency weights over the sampled epoch: rare classes (arrow boards) still count.
    w = np.where(counts > 0, 1.0 / np.sqrt(np.maximum(counts, 1)), 0.0)
    w = w / (w * counts).sum() * counts.sum()
    loss_fn = torch.nn.CrossEntropyLoss(weight=torch.tensor(w, dtype=torch.float32), label_smoothing=0.05)
    opt = torch.optim.AdamW(net.parameters(), lr=3e-3, weight_decay=1e-3)
    steps = epochs * ((int(counts.sum()) + 127) // 128)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=3e-3, total_steps=steps)
    Xt = torch.from_numpy(X).permute(0, 3, 1, 2).float()
    Ft = torch.from_numpy(F)
    yt = torch.from_numpy(y)
    for ep in range(epochs):
        net.train()
        order = epoch_sample(y, rng, per_class)
        total, correct, n = 0.0, 0, 0
        t0 = time.time()
        for i in range(0, len(order), 128):
            idx = torch.from_numpy(order[i:i + 128])
            xb = augment(torch, Xt[idx], rng)
            xb = (xb / 255.0 - MEAN) / STD
            out = net(xb, Ft[idx])
            loss = loss_fn(out, yt[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss) * len(idx)
            correct += int((out.argmax(1) == yt[idx]).sum())
            n += len(idx)
        log(f"  epoch {ep + 1}/{epochs}: loss {total / n:.3f}, train acc {correct / n:.3f} ({time.time() - t0:.0f} s)")
    net.eval()
    return net


def auc(scores, positive):
    """Area under the ROC curve (probability a random positive outranks a random negative; ties half)."""
    pos, neg = scores[positive], scores[~positive]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    order = np.argsort(np.concatenate([pos, neg]), kind="mergesort")
    ranks = np.empty(len(order))
    ranks[order] = np.arange(1, len(order) + 1)
    allv = np.concatenate([pos, neg])
    for v in np.unique(allv):  # average ranks of ties
        m = allv == v
        ranks[m] = ranks[m].mean()
    return float((ranks[:len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def predict(torch, net, X, F):
    with torch.no_grad():
        x = (torch.from_numpy(X).permute(0, 3, 1, 2).float() / 255.0 - MEAN) / STD
        return torch.softmax(net(x, torch.from_numpy(F)), dim=1).numpy()


def export(torch, net, path):
    wrap = Exported(torch, net)
    wrap.eval()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    crops = torch.zeros(1, 3, common.INPUT, common.INPUT)
    geom = torch.zeros(1, common.NUM_FEATURES)
    torch.onnx.export(wrap, (crops, geom), path, input_names=["crops", "geometry"], output_names=["probabilities"],
                      dynamic_axes={"crops": {0: "n"}, "geometry": {0: "n"}, "probabilities": {0: "n"}},
                      opset_version=12, do_constant_folding=True)
    import onnx

    onnx.checker.check_model(onnx.load(path))


def write_card(out_dir):
    card = os.path.join(out_dir, "crop_verifier.yaml")
    with open(card, "w") as f:
        f.write("# The crop verifier's contract (read by src/workzone/verify/crop_verifier.cpp).\n")
        f.write(f"input: {common.INPUT}\ncontext: {common.CONTEXT}\nmin_side: {common.MIN_SIDE}\nfill: {common.FILL}\n")
        f.write("# Features after the pixels: box h / H, log(h / w), centre row / H, bottom row / H, the proposal's\n"
                "# score, then one-hot of the proposal's class in this order:\n")
        f.write("proposal_classes: [" + ", ".join(json.dumps(c) for c in common.PROPOSAL_CLASS_LIST) + "]\n")
        f.write("classes:\n")
        for name, roadwork in common.CLASSES:
            f.write(f"  - {{name: {name}, roadwork: {json.dumps(roadwork) if roadwork else 'null'}}}\n")


def load_all(args, log):
    recs = dataset.load_labels(args.labels)
    log(f"{len(recs)} labelled proposals")
    X, F, y, g = dataset.labelled_crops(recs, jitter=args.jitter, seed=args.seed)
    log(f"{len(y)} crops from labels")
    if args.workzone:
        sx, sf, sy, sg = dataset.synthetic_crops(args.workzone, args.work, seed=args.seed)
        log(f"{len(sy)} synthetic crops")
        X, F, y, g = np.concatenate([X, sx]), np.concatenate([F, sf]), np.concatenate([y, sy]), g + sg
    return X, F, y, g


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = common.repo_root()
    ap.add_argument("--labels", default=os.path.join(root, "tests", "data", "labels", "crops.jsonl"))
    ap.add_argument("--out", default=os.path.join(root, "models", "crop_verifier"))
    ap.add_argument("--work", default=os.path.join(root, "out", "train_crop_verifier"))
    ap.add_argument("--workzone", default=os.path.join(root, "build", "release", "bin", "workzone"),
                    help="workzone binary for the synthetic crops ('' = none)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--epochs", type=int, default=12)
    ap.add_argument("--jitter", type=int, default=1)
    ap.add_argument("--folds", action="store_true", help="also one model per held-out clip")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    import torch

    torch.set_num_threads(args.threads)
    torch.use_deterministic_algorithms(True)
    os.makedirs(args.work, exist_ok=True)
    if args.workzone and not os.path.exists(args.workzone):
        sys.exit(f"{args.workzone}: no workzone binary (build the release preset, or pass --workzone '')")
    log = lambda m: print(m, flush=True)  # noqa: E731
    X, F, y, g = load_all(args, log)
    log("classes: " + ", ".join(f"{n} {c}" for n, c in zip(common.CLASS_NAMES, np.bincount(y, minlength=len(common.CLASSES)))))
    g = np.array(g)
    report = {}
    if args.folds:
        clips = sorted(set(g) - {"synth"})
        for clip in clips:
            log(f"fold {clip}: training without its {int((g == clip).sum())} crops")
            tr = g != clip
            net = train(torch, X[tr], F[tr], y[tr], args.seed, args.epochs, log)
            p = predict(torch, net, X[~tr], F[~tr])
            acc = float((p.argmax(1) == y[~tr]).mean())
            fg = float(((p[:, 0] < 0.5) == (y[~tr] > 0)).mean())
            dev = y[~tr] > 0
            auc_model, auc_cue = auc(1.0 - p[:, 0], dev), auc(F[~tr][:, 4], dev)
            log(f"fold {clip}: held-out crop accuracy {acc:.3f}, device-vs-background {fg:.3f}, "
                f"AUC model {auc_model:.3f} vs cue score {auc_cue:.3f}")
            report[clip] = {"crops": int((~tr).sum()), "accuracy": acc, "device_vs_background": fg,
                            "auc_model": auc_model, "auc_cue_score": auc_cue}
            export(torch, net, os.path.join(args.out, "folds", f"{clip}.onnx"))
        with open(os.path.join(args.work, "folds.json"), "w") as f:
            json.dump(report, f, indent=1)
    log("final model: all material")
    net = train(torch, X, F, y, args.seed, args.epochs, log)
    export(torch, net, os.path.join(args.out, "crop_verifier.onnx"))
    write_card(args.out)
    log(f"wrote {os.path.join(args.out, 'crop_verifier.onnx')}")


if __name__ == "__main__":
    main()

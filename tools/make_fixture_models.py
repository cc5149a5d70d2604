#!/usr/bin/python3
"""Builds the small ONNX fixture models the tests run (Debian python3-onnx; no weights from anywhere).

Each module in tools/fixtures/ exposes build(out_dir) and writes its models there.
Usage: make_fixture_models.py OUT_DIR
"""
import importlib.util
import pathlib
import sys


def main() -> int:
    out = pathlib.Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted((pathlib.Path(__file__).parent / "fixtures").glob("*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        module.build(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

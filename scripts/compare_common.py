"""What the scripts/compare_*.py scripts share: the example files they run
and their command line (`dump BINARY DIR`, `diff DIR_BEFORE DIR_AFTER`)."""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
TRACTOR_SCHEMAS = ("overturn.tractor.v1", "overturn.configuration.v1")


def example_files(schemas=TRACTOR_SCHEMAS):
    """The files of examples/ whose schema is one of `schemas`, by name."""
    for p in sorted((ROOT / "examples").glob("*.toml")):
        text = p.read_text()
        if any(f'schema = "{s}"' in text for s in schemas):
            yield p


def main(doc, dump, diff):
    """Run `dump` or `diff` from the command line; else print `doc` and exit 1."""
    if len(sys.argv) == 4 and sys.argv[1] == "dump":
        dump(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "diff":
        diff(sys.argv[2], sys.argv[3])
    else:
        sys.exit(doc)

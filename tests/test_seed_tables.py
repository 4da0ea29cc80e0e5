"""Every seed table file (problems/data/*_seed_tables.toml): parses, holds finite numbers (or nan: a
value the seed does not print), and names the seed table / figure / section of every top-level entry."""
import math
import re
import tomllib
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "problems" / "data"
FILES = sorted(DATA.glob("*_seed_tables.toml"))
REF = re.compile(r"(Table|Tables|Fig\.|Figs\.|§|Section) ?[0-9IH]")


def _numbers(x):
    if isinstance(x, dict):
        for v in x.values():
            yield from _numbers(v)
    elif isinstance(x, list):
        for v in x:
            yield from _numbers(v)
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield x


def test_the_chapters_have_their_seed_tables():
    assert {f.name.split("_")[0] for f in FILES} >= {"ch4", "ch5", "ch8"}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_seed_table_file(path):
    text = path.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    assert data and all(math.isfinite(v) or math.isnan(v) for v in _numbers(data))
    for key in data:
        # the text of this top-level entry: from its first header to the next top-level header
        start = re.search(rf"^\[\[?{re.escape(key)}[\].]", text, re.M)
        assert start, key
        nxt = [m.start() for m in re.finditer(r"^\[\[?([A-Za-z0-9_]+)[\].]", text, re.M)
               if m.start() > start.start() and m.group(1) != key]
        # the comment block just above the entry counts too
        above = text.rfind("\n\n", 0, start.start())
        region = text[max(above, 0):nxt[0] if nxt else len(text)]
        assert REF.search(region), f"{path.name}: [{key}] names no seed table, figure or section"

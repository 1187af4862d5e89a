"""Writing failures to the output folder, grouped by signature.

Layout of ``OUT/``:

- ``failures/NNNNN-ORACLE-KIND/``: one folder per failing input: the input
  files as run (``program.pl``, or the case's files), ``shrunk.pl`` (the
  smallest input found that fails the same way, when shrunk) and
  ``failure.json`` (oracle, step, kind, message, signature, seed and index).
- ``failures.jsonl``: one line per failure, as it is found.
- ``hard/INDEX.pl``: programs doorlog hung on that ProbLog 2.3 cannot answer
  either (see :mod:`tools.fuzz.problog`); counted, not failures.
- ``summary.json``: the counts and every signature with its number of
  failures and the folder of its first example (rewritten as the run goes).

``keep_inputs`` keeps every failure with its input in memory (``kept``), for
a caller (the CI test) that judges them itself.

Shrinking costs many runs, so by default only the first few failures of each
signature are shrunk; the rest are written as run (``--shrink-per-signature 0``
shrinks every one).
"""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from pathlib import Path

from tools.fuzz.oracles import Failure
from tools.fuzz.runner import file_bytes


class Recorder:
    def __init__(self, out: Path | None, shrink_per_signature: int = 5,
                 keep_inputs: bool = False):
        self.out = out
        self.kept: list[tuple[Failure, dict, str]] | None = [] if keep_inputs else None
        self.shrink_per_signature = shrink_per_signature
        self.signatures: Counter = Counter()
        self.by_oracle: Counter = Counter()
        self.examples: dict[str, dict] = {}
        self.count = 0
        if out:
            (out / "failures").mkdir(parents=True, exist_ok=True)

    def wants_shrink(self, failure: Failure) -> bool:
        return not self.shrink_per_signature or \
            self.signatures[failure.signature] < self.shrink_per_signature

    def add(self, failure: Failure, where: dict, original: str, shrunk: str | None,
            files: dict[str, dict]) -> None:
        self.count += 1
        if self.kept is not None:
            self.kept.append((failure, where, original))
        self.signatures[failure.signature] += 1
        self.by_oracle[failure.oracle] += 1
        entry = failure.to_dict() | {"signature": failure.signature} | where
        if self.out:
            kind = re.sub(r"[^A-Za-z0-9]+", "_", failure.kind)[:40]
            folder = self.out / "failures" / f"{self.count:05d}-{failure.oracle}-{kind}"
            folder.mkdir(parents=True, exist_ok=True)
            for name, content in files.items():
                (folder / name).write_bytes(file_bytes(content))
            if shrunk is not None:
                (folder / "shrunk.pl").write_text(shrunk, encoding="utf-8",
                                                  errors="surrogatepass")
            entry["folder"] = str(folder)
            (folder / "failure.json").write_text(json.dumps(entry, indent=1) + "\n")
            with open(self.out / "failures.jsonl", "a", encoding="utf-8") as log:
                log.write(json.dumps(entry) + "\n")
        if shrunk is not None:
            entry["shrunk"] = shrunk[:2000]
        self.examples.setdefault(failure.signature, entry)

    def add_hard(self, index: int, text: str) -> None:
        """Keep a program that neither engine answers in time."""
        if self.out:
            (self.out / "hard").mkdir(exist_ok=True)
            (self.out / "hard" / f"{index:06d}.pl").write_text(text, encoding="utf-8",
                                                               errors="surrogatepass")

    def summary(self, counts: dict) -> dict:
        return {"counts": dict(counts), "failures": self.count,
                "failures by oracle": dict(self.by_oracle),
                "signatures": [{"signature": s, "count": n, "example": self.examples[s]}
                               for s, n in self.signatures.most_common()]}

    def write_summary(self, counts: dict) -> None:
        if not self.out:
            return
        path = self.out / "summary.json"
        temp = path.with_suffix(".tmp")
        temp.write_text(json.dumps(self.summary(counts), indent=1, default=str) + "\n")
        os.replace(temp, path)

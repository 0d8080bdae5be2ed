"""Where a study keeps what it has done: rows.jsonl, one finished sample a line after a header
that names the study (a hash of its samples and of the FMU archives). A study started again with
the same spec and FMUs runs only the samples that have no row yet; a line cut short by an
interrupted run is dropped."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path


def study_key(samples: list[dict], fmu_hashes: list[str]) -> str:
    text = json.dumps({"samples": samples, "fmus": fmu_hashes}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class Checkpoint:
    def __init__(self, path: Path, key: str, size: int, fresh: bool):
        self.path = path
        self.rows: dict[int, dict] = {}
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists() and not fresh:
            self._load(key)
        else:
            path.write_text(json.dumps({"study": key, "size": size}) + "\n")
        self._file = open(path, "a", encoding="utf-8")

    def _load(self, key: str) -> None:
        lines = self.path.read_text(encoding="utf-8").split("\n")
        try:
            header = json.loads(lines[0])
        except json.JSONDecodeError:
            header = {}
        if header.get("study") != key:
            raise RuntimeError(
                f"{self.path} holds the rows of another study (another spec or other FMUs): "
                "give --fresh to start again, or another --out"
            )
        good = [lines[0]]
        for line in lines[1:]:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                break  # the line an interrupted run was writing, and nothing after it
            self.rows[row["index"]] = row
            good.append(line)
        self.path.write_text("\n".join(good) + "\n", encoding="utf-8")

    def add(self, line: str) -> dict:
        row = json.loads(line)
        if row["index"] not in self.rows:
            self._file.write(line.rstrip("\n") + "\n")
            self._file.flush()
            self.rows[row["index"]] = row
        return row

    def close(self) -> None:
        self._file.close()

"""Output is written through one writer: it never overwrites or deletes a file eomgen did not create, writes
atomically, and a failed run leaves the previous output intact."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from eomgen.cli import main
from eomgen.writer import MANIFEST, OutputDirectory, OutputError, write_file, write_files

ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / "robots" / "saha_one_link.yaml"


def test_writes_and_records(tmp_path):
    write_files(tmp_path / "out", {"a.txt": "one\n", "sub/b.bin": b"\x00\x01"})
    assert (tmp_path / "out" / "a.txt").read_text() == "one\n"
    assert (tmp_path / "out" / "sub" / "b.bin").read_bytes() == b"\x00\x01"
    manifest = json.loads((tmp_path / "out" / MANIFEST).read_text())
    assert set(manifest["files"]) == {"a.txt", "sub/b.bin"}
    # its own files may be replaced, and no temporary file is left behind
    write_files(tmp_path / "out", {"a.txt": "two\n"})
    assert (tmp_path / "out" / "a.txt").read_text() == "two\n"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [MANIFEST, "a.txt", "sub"]


def test_never_overwrites_a_foreign_file(tmp_path):
    (tmp_path / "driver.c").write_text("mine\n")
    with pytest.raises(OutputError, match="driver.c: exists and was not written by eomgen"):
        write_files(tmp_path, {"new.h": "x\n", "driver.c": "generated\n"})
    assert (tmp_path / "driver.c").read_text() == "mine\n"
    assert not (tmp_path / "new.h").exists()  # nothing is written unless everything may be


def test_never_overwrites_a_user_edit(tmp_path):
    write_files(tmp_path, {"robot.py": "generated\n"})
    (tmp_path / "robot.py").write_text("generated, then edited\n")
    with pytest.raises(OutputError, match="changed since eomgen wrote it"):
        write_files(tmp_path, {"robot.py": "regenerated\n"})
    assert (tmp_path / "robot.py").read_text() == "generated, then edited\n"
    assert OutputDirectory(tmp_path).remove(["robot.py"]) == []
    assert (tmp_path / "robot.py").exists()


def test_identical_foreign_file_is_adopted(tmp_path):
    (tmp_path / "same.txt").write_text("x\n")
    write_files(tmp_path, {"same.txt": "x\n"})
    assert OutputDirectory(tmp_path).created("same.txt")


def test_remove_only_what_it_created(tmp_path):
    write_files(tmp_path, {"old.h": "x\n"})
    (tmp_path / "foreign.h").write_text("y\n")
    assert OutputDirectory(tmp_path).remove(["old.h", "foreign.h"]) == ["old.h"]
    assert not (tmp_path / "old.h").exists() and (tmp_path / "foreign.h").exists()


@pytest.mark.parametrize("name", ["../escape.txt", "/abs.txt", MANIFEST])
def test_refuses_names_outside_the_directory(tmp_path, name):
    with pytest.raises(OutputError, match="not a plain relative file name"):
        write_files(tmp_path / "out", {name: "x"})


def test_symlink_is_not_followed(tmp_path):
    (tmp_path / "target.txt").write_text("precious\n")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "a.txt").symlink_to(tmp_path / "target.txt")
    with pytest.raises(OutputError, match="not a regular file"):
        write_files(tmp_path / "out", {"a.txt": "x"})
    assert (tmp_path / "target.txt").read_text() == "precious\n"


def test_single_file_and_directory_errors(tmp_path):
    write_file(tmp_path / "r.urdf", "<robot/>\n")
    write_file(tmp_path / "r.urdf", "<robot name='x'/>\n")
    with pytest.raises(OutputError, match="is a directory"):
        write_file(tmp_path, "x")
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="expected a directory"):
        write_files(tmp_path / "file", {"a": "b"})


def test_generate_refuses_to_clobber_and_keeps_previous_output(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", str(ROBOT), "--target", "c", "--out", str(out), "--quiet"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "saha_one_link.h").write_text("/* edited by hand */\n")
    assert main(["generate", str(ROBOT), "--target", "c", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("eomgen: error: ") and "saha_one_link.h" in err[0]
    assert (out / "saha_one_link.h").read_text() == "/* edited by hand */\n"
    assert (out / "saha_one_link.c").read_bytes() == before["saha_one_link.c"]


def test_convert_refuses_to_overwrite_a_foreign_file(tmp_path, capsys):
    target = tmp_path / "robot.urdf"
    target.write_text("not mine\n")
    assert main(["convert", str(ROBOT), "--to", "urdf", "--out", str(target), "--quiet"]) == 2
    assert "robot.urdf: exists and was not written by eomgen" in capsys.readouterr().err
    assert target.read_text() == "not mine\n"

"""docs/extending.md is a working recipe: its example target, extracted from the page, installs as a package
of its own (no network: ``pip install --no-deps --no-build-isolation --no-index --target``) and
``eomgen generate --target opcount`` finds it through the ``eomgen.targets`` entry point, in a subprocess
whose PYTHONPATH is that install and this repository.

One pip install for the module (a module-scoped fixture); the subprocesses then take a few seconds.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import eomgen

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "extending.md"
ROBOT = ROOT / "robots" / "khatib_rr.yaml"
PACKAGE = "eomgen-opcount"
FENCE = re.compile(r"^```\w+ file=(\S+)\n(.*?)^```$", re.S | re.M)


def doc_files() -> dict[str, str]:
    """``{path: text}`` of the fenced blocks of docs/extending.md marked ``file=<path>``."""
    return {path: body for path, body in FENCE.findall(DOC.read_text(encoding="utf-8"))}


@pytest.fixture(scope="module")
def plugin(tmp_path_factory):
    """(site folder, environment) with the doc's example package installed into the site folder."""
    tmp = tmp_path_factory.mktemp("plugin")
    for rel, body in doc_files().items():
        path = tmp / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(body, encoding="utf-8")
    site = tmp / "site"
    env = {k: v for k, v in os.environ.items() if not k.startswith("PIP_")}
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1", PIP_ROOT_USER_ACTION="ignore")
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
         "--target", str(site), str(tmp / PACKAGE)],
        capture_output=True, text=True, env=env, timeout=300,
    )
    assert proc.returncode == 0, f"pip install of the docs/extending.md example failed:\n{proc.stdout}\n{proc.stderr}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), str(ROOT)]), PYTHONHASHSEED="0")
    return site, env, tmp


def run(env, cwd, *args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=300)


def test_the_doc_holds_the_whole_package():
    files = doc_files()
    assert set(files) == {f"{PACKAGE}/pyproject.toml", f"{PACKAGE}/eomgen_opcount/__init__.py",
                          f"{PACKAGE}/eomgen_opcount/templates/table.md.j2"}
    assert '[project.entry-points."eomgen.targets"]' in files[f"{PACKAGE}/pyproject.toml"]
    assert "def templates(self)" in files[f"{PACKAGE}/eomgen_opcount/__init__.py"]


def test_the_subprocess_uses_this_repository_and_the_installed_plugin(plugin):
    site, env, tmp = plugin
    code = ("import eomgen, eomgen_opcount\nfrom importlib import metadata\n"
            "from eomgen.targets import targets\n"
            "print(eomgen.__file__)\nprint(eomgen_opcount.__file__)\n"
            "print(sorted(e.name for e in metadata.entry_points(group='eomgen.targets')))\n"
            "print(type(targets()['opcount']).__name__)\n")
    proc = run(env, tmp, "-c", code)
    assert proc.returncode == 0, proc.stderr
    eomgen_file, plugin_file, names, kind = proc.stdout.splitlines()
    assert Path(eomgen_file).resolve() == (ROOT / "eomgen" / "__init__.py").resolve()
    assert Path(plugin_file).resolve().is_relative_to(site.resolve())
    assert "opcount" in names and kind == "OpCountTarget"


def test_generate_with_the_plugin_target(plugin):
    site, env, tmp = plugin
    out = tmp / "out"
    proc = run(env, tmp, "-m", "eomgen", "generate", str(ROBOT), "--target", "opcount", "--out", str(out),
               "--opcount-order", "cost", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    assert sorted(p.name for p in out.iterdir()) == [".eomgen-manifest.json", "khatib_rr_ops.md"]
    text = (out / "khatib_rr_ops.md").read_text(encoding="utf-8")

    d = eomgen.derive(ROBOT)
    module = d.module()
    assert text.startswith(f"# Operation counts of khatib_rr ({module.dof} DOF)\n")
    assert module.provenance.source_hash in text and f"eomgen {module.provenance.version}" in text
    rows = [line.strip("|").split("|") for line in text.splitlines() if re.match(r"^\| [a-z_]+ \|", line)]
    rows = [[cell.strip() for cell in row] for row in rows if row[0].strip() != "function"]
    assert [row[0] for row in rows] == sorted((r.name for r in module.routines),
                                              key=lambda n: (-d.routine(n).op_count().total, n))
    for name, inputs, shape, mul, add, div, trig, sqrt, total, temps in rows:
        r = d.routine(name)
        ops = r.op_count()
        assert inputs == ", ".join(a.name for a in r.inputs)
        assert shape == " x ".join(map(str, r.outputs[0].shape))
        assert [int(mul), int(add), int(div), int(trig), int(sqrt), int(total)] == [
            ops.mul, ops.add, ops.div, ops.trig, ops.sqrt, ops.total], name
        assert int(temps) == len(r.assignments)

    bad = run(env, tmp, "-m", "eomgen", "generate", str(ROBOT), "--target", "opcount", "--out", str(out),
              "--opcount-order", "size", "--quiet")
    assert bad.returncode != 0 and "--opcount-order" in bad.stderr and "invalid choice" in bad.stderr


def test_help_lists_the_plugin_and_its_flag(plugin):
    site, env, tmp = plugin
    proc = run(env, tmp, "-m", "eomgen", "generate", "--help")
    assert proc.returncode == 0, proc.stderr
    help_text = " ".join(proc.stdout.split())
    assert "opcount" in help_text and "--opcount-order {module,cost}" in help_text
    assert "Markdown table <name>_ops.md" in help_text and "(opcount target; default module)" in help_text
    assert "octave" in help_text  # the built-in targets are still there


def test_default_order_in_process(plugin):
    """The same package imported here (module order by default; an unknown option is a clear error)."""
    site, env, tmp = plugin
    sys.path.insert(0, str(site))
    try:
        import eomgen_opcount
    finally:
        sys.path.remove(str(site))
    module = eomgen.derive(ROBOT).module()
    target = eomgen_opcount.TARGET
    (text,) = target.files(module, target.options()).values()
    names = [m.group(1) for m in re.finditer(r"^\| ([a-z_]+) \|", text, re.M) if m.group(1) != "function"]
    assert names == [r.name for r in module.routines]
    with pytest.raises(eomgen.EomgenError, match="no option"):
        target.options.build("opcount", {"order": "cost"})

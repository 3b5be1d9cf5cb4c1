"""The package as a user installs it: a built wheel in a fresh virtual environment, run from an
empty folder, finds its shipped worlds and trees; pyproject lists every package."""

from __future__ import annotations

import subprocess
import sys
import tomllib
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_pyproject_lists_every_package() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]
    listed = set(config["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in [*ROOT.glob("vtm_bt/**/__init__.py"), *ROOT.glob("behaviours/__init__.py")]}
    mapped = set(config["setuptools"]["package-dir"])
    assert listed == found | mapped
    assert {(ROOT / d).is_dir() for d in config["setuptools"]["package-dir"].values()} == {True}


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv holding only the wheel built from this checkout; the dependencies come from
    the running environment's site-packages through a path file (no download, and without the
    running environment's editable install of vtm-bt)."""
    work = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(work / "dist"), str(ROOT)], check=True)
    wheel = next((work / "dist").glob("vtm_bt-*.whl"))
    env = work / "venv"
    venv.EnvBuilder(with_pip=False).create(env)
    python = env / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q",
                    "--no-deps", str(wheel)], check=True)
    site = subprocess.run([str(python), "-c", "import site; print(site.getsitepackages()[0])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    deps = [p for p in sys.path if p.endswith("site-packages")]
    (Path(site) / "outer-deps.pth").write_text("\n".join(deps) + "\n", encoding="utf-8")
    return env


def vtm_bt(env: Path, cwd: Path, *args: str) -> str:
    done = subprocess.run([str(env / "bin" / "vtm-bt"), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_wheel_installed_elsewhere_finds_its_worlds_and_trees(installed: Path,
                                                                tmp_path: Path) -> None:
    where = subprocess.run([str(installed / "bin" / "python"), "-c",
                            "import vtm_bt, vtm_bt.shipped as s; print(vtm_bt.__file__); "
                            "print(s.path('worlds', 'lounge')); print(s.path('trees', "
                            "'nao_navigate')); from vtm_bt.experiments.common import "
                            "default_tree as d; print(d('pioneer'))"],
                           cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    module, world, tree, default = where.split()
    for path in (module, world, tree, default):  # the wheel's copies, not the checkout's
        assert Path(path).is_relative_to(installed), path
    assert vtm_bt(installed, tmp_path, "--version").startswith("vtm-bt ")
    assert "teach the shipped lounge" in vtm_bt(installed, tmp_path, "demo", "--help").lower()
    out = vtm_bt(installed, tmp_path, "world", "show", "lounge", "-o", "top.png")
    assert "top view of lounge" in out and (tmp_path / "top.png").stat().st_size > 1000

"""The sdist carries what its own test suite and docs need, and the package ships its metadata.

The sdist is built offline (``--no-isolation``: the ``test`` extra installs ``build`` and the
setuptools the build requires), so the check runs wherever the suite runs.
"""

import subprocess
import sys
import tarfile
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sdist(tmp_path_factory) -> tarfile.TarFile:
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [sys.executable, "-m", "build", "--sdist", "--no-isolation", "--outdir", str(out), str(ROOT)],
        check=True,
        capture_output=True,
        text=True,
    )
    (archive,) = out.glob("fairspline-*.tar.gz")
    with tarfile.open(archive) as tar:
        yield tar


def _members(tar: tarfile.TarFile) -> set[str]:
    # Names relative to the sdist's top directory, fairspline-<version>/.
    return {name.split("/", 1)[1] for name in tar.getnames() if "/" in name}


def test_sdist_carries_docs_examples_tests_license_and_type_marker(sdist):
    names = _members(sdist)
    for path in (
        "LICENSE",
        "CHANGELOG.md",
        "pyproject.toml",
        "src/fairspline/py.typed",
        "rust/Cargo.toml",
        "rust/Cargo.lock",
        "rust/src/lib.rs",
        "src/fairspline/data/logspiral.csv",
        "src/fairspline/web/static/index.html",
        # the 3D view's three.js, served by the editor itself (no CDN), with its licence
        "src/fairspline/web/static/vendor/three/three.module.js",
        "src/fairspline/web/static/vendor/three/three.core.js",
        "src/fairspline/web/static/vendor/three/OrbitControls.js",
        "src/fairspline/web/static/vendor/three/LICENSE",
        "docs/conf.py",
        "docs/index.md",
        "docs/design.md",
        "examples/quickstart.py",
        "tests/conftest.py",
        "tests/test_examples.py",
        "tests/test_packaging.py",
        "bench/_timing.py",
    ):
        assert path in names, f"{path} missing from the sdist"
    # Every tracked file under these folders, not only the ones named above.
    for folder in ("docs", "examples", "tests", "bench"):
        tracked = {str(p.relative_to(ROOT)) for p in (ROOT / folder).rglob("*") if p.is_file()}
        tracked = {p for p in tracked if "__pycache__" not in p and not p.startswith("docs/_build")}
        assert tracked <= names, f"missing from the sdist: {sorted(tracked - names)[:5]}"


def test_sdist_leaves_out_build_output_and_caches(sdist):
    names = _members(sdist)
    assert not [n for n in names if n.startswith(("docs/_build", ".venv", "dist/", ".git/"))]
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


def test_sdist_metadata_has_the_spdx_license(sdist):
    (pkg_info,) = [m for m in sdist.getmembers() if m.name.count("/") == 1 and m.name.endswith("/PKG-INFO")]
    text = sdist.extractfile(pkg_info).read().decode()
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert "\nLicense-Expression: MIT\n" in text
    assert "\nLicense-File: LICENSE\n" in text
    assert f"\nVersion: {version}\n" in text


def test_py_typed_is_package_data_and_versions_agree():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in config["tool"]["setuptools"]["package-data"]["fairspline"]
    assert (ROOT / "src" / "fairspline" / "py.typed").is_file()
    import fairspline

    assert fairspline.__version__ == config["project"]["version"]

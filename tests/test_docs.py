"""The documentation site (issue 27): it builds with warnings as errors, offline, every gallery
example runs and draws its figure, and a real browser finds every page, image and link.

The site's sources (``docs/`` and ``examples/``) are copied into a temporary folder and built
there (``python -m sphinx -W -b html docs OUT``), so that every example runs afresh
(sphinx-gallery skips unchanged examples in a folder it has built before) and nothing is
written into the checkout.  Headless Chromium (as in ``tests/test_browser.py``) then opens
every built page from ``file://``: each image must load (``naturalWidth > 0``), each internal
link must name a page that was built and an anchor that page has, and no page may ask the
network for anything.  Without Chromium the browser tests skip, saying so.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlparse

import pytest

pytest.importorskip("sphinx", reason="the docs tools are not installed: pip install -c constraints.txt '.[docs]'")
pytest.importorskip(
    "sphinx_gallery", reason="sphinx-gallery is not installed: pip install -c constraints.txt '.[docs]'"
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted(p.stem for p in (ROOT / "examples").glob("plot_*.py"))
README_LIMIT = 15_000  # bytes: the README is the front door, the docs hold the rest


def build_site(site: Path) -> tuple[Path, subprocess.CompletedProcess]:
    """Copy docs/ and examples/ under ``site`` (src/ and tests/ linked) and build the HTML."""
    site.mkdir(parents=True, exist_ok=True)
    shutil.copytree(ROOT / "docs", site / "docs", ignore=shutil.ignore_patterns("auto_examples", "_build"))
    shutil.copytree(ROOT / "examples", site / "examples")
    for name in ("src", "tests", "urdf"):  # conf.py imports src/; the ROS example reads tests/data
        (site / name).symlink_to(ROOT / name, target_is_directory=True)
    out = site / "html"
    env = {**os.environ, "MPLBACKEND": "agg", "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "docs", str(out)],
        cwd=site,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    return out, proc


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The built site (its html folder); the build's failure is the first test's failure."""
    root = tmp_path_factory.mktemp("site")
    start = time.monotonic()
    out, proc = build_site(root)
    print(f"docs built in {time.monotonic() - start:.0f} s")
    return {"out": out, "proc": proc, "root": root}


def test_the_site_builds_with_warnings_as_errors(site):
    proc = site["proc"]
    assert proc.returncode == 0, f"sphinx -W failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
    assert (site["out"] / "index.html").is_file()


def _html(out: Path, page: str) -> str:
    path = out / page
    assert path.is_file(), f"{page} was not built"
    return path.read_text()


def test_every_page_is_built(site):
    out = site["out"]
    sources = [p.relative_to(ROOT / "docs") for p in (ROOT / "docs").rglob("*.md")]
    sources = [p for p in sources if p.parts[0] not in ("auto_examples", "_build")]
    assert len(sources) >= 20
    for src in sources:
        _html(out, str(src.with_suffix(".html")))
    # the user guide's pages are in the navigation of the front page
    index = _html(out, "index.html")
    for page in ("getting-started", "my-robot", "conventions", "theory", "api/index", "auto_examples/index"):
        assert f'href="{page}.html"' in index, page


API_PACKAGES = sorted(p.stem for p in (ROOT / "docs" / "api").glob("*.md") if p.stem not in ("index", "mmdyn"))


@pytest.mark.parametrize("package", API_PACKAGES)
def test_the_api_reference_documents_every_public_class_and_function(site, package):
    """Each package page has an entry for every class and function of the package's __all__
    (an automodule that documents nothing builds without a warning: this is the check)."""
    import importlib
    import inspect

    module = importlib.import_module(f"mmdyn.{package}")
    page = _html(site["out"], f"api/{package}.html")
    public = [
        n for n in module.__all__ if inspect.isclass(getattr(module, n)) or inspect.isfunction(getattr(module, n))
    ]
    assert public, package
    missing = [n for n in public if f'id="mmdyn.{package}.{n}"' not in page]
    assert not missing, f"api/{package}.html documents none of {missing}"


def test_the_api_front_page_documents_load_and_the_robot(site):
    page = _html(site["out"], "api/mmdyn.html")
    for name in ("load", "LoadOptions", "MobileManipulator", "MobileManipulator.reduced", "inverse_kinematics"):
        assert f'id="mmdyn.{name}"' in page, name


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_gallery_example_ran_and_drew_its_figure(site, name):
    out = site["out"]
    page = _html(out, f"auto_examples/{name}.html")
    figure = f"sphx_glr_{name}_001.png"
    assert figure in page, f"{name}: no figure on its page"
    assert (out / "_images" / figure).stat().st_size > 5000
    # the example states its time; sphinx-gallery records the time it took
    assert re.search(r"Takes about \d+ s", (ROOT / "examples" / f"{name}.py").read_text()), name
    times = (site["root"] / "docs" / "auto_examples" / "sg_execution_times.rst").read_text()
    took = re.search(rf"``{name}\.py``\)\s*\n\s*- (\d+):(\d+\.\d+)", times)
    assert took, f"{name} is not in sphinx-gallery's execution times"
    print(f"{name}: {int(took[1]) * 60 + float(took[2]):.1f} s")


def test_the_theory_page_cites_both_papers(site):
    from mmdyn.papers import CITATIONS

    page = _html(site["out"], "theory.html")
    for key in ("omni", "diff"):
        title = CITATIONS[key].split('"')[1]
        assert title in page.replace("&quot;", '"'), key


def test_no_page_loads_anything_from_the_network(site):
    pattern = re.compile(r"<(?:script|link|img)[^>]+(?:src|href)=[\"'](?:https?:)?//", re.I)
    for page in site["out"].rglob("*.html"):
        hit = pattern.search(page.read_text())
        assert hit is None, f"{page.relative_to(site['out'])}: {hit[0] if hit else ''}"


def test_the_readme_is_the_front_door():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.encode()) <= README_LIMIT, len(readme.encode())
    links = re.findall(r"\]\((docs/[^)#\s]+)", readme)
    assert len(links) >= 8, links
    for link in links:
        assert (ROOT / link).exists(), link
    assert "python -m sphinx -W -b html docs" in readme
    from mmdyn.papers import CITATIONS

    for citation in CITATIONS.values():
        assert citation.split('"')[1] in readme


# ------------------------------------------------------------------------- real browser
#: run in each page: its images, its links, the ids it defines, what it fetched
PAGE_PROBE = """(() => ({
  images: Array.from(document.images).map(i => ({src: i.currentSrc || i.src, ok: i.complete && i.naturalWidth > 0})),
  links: Array.from(document.querySelectorAll('a[href]')).map(a => a.href),
  ids: Array.from(document.querySelectorAll('[id]')).map(e => e.id),
  resources: performance.getEntriesByType('resource').map(r => r.name),
}))()"""


def browse(browser, out: Path) -> dict[str, list[str]]:
    """Open every page of the site ``out`` in ``browser``; return the problems found by kind."""
    pages = sorted(p for p in out.rglob("*.html") if "_static" not in p.parts and "_sources" not in p.parts)
    seen: dict[Path, dict] = {}
    for page in pages:
        url = page.as_uri()
        browser.call("Page.navigate", url=url)
        browser.wait_for(
            f"location.href.split('#')[0] === {json.dumps(url)} && document.readyState === 'complete' && "
            "Array.from(document.images).every(i => i.complete)",
            timeout=30,
            what=f"{page.relative_to(out)} to load",
        )
        seen[page] = browser.evaluate(PAGE_PROBE)
    problems: dict[str, list[str]] = {"images": [], "links": [], "network": []}
    for page, probe in seen.items():
        where = str(page.relative_to(out))
        problems["images"] += [f"{where}: {i['src']}" for i in probe["images"] if not i["ok"]]
        problems["network"] += [f"{where}: {r}" for r in probe["resources"] if not r.startswith("file:")]
        for href in probe["links"]:
            target, anchor = urldefrag(href)
            parsed = urlparse(target)
            if parsed.scheme != "file":
                continue  # an external link (GitHub, crocoddyl): not followed offline
            path = Path(unquote(parsed.path))
            if path.is_dir():
                path = path / "index.html"
            if not path.exists():
                problems["links"].append(f"{where}: {href} (no such page)")
            elif anchor and path.suffix == ".html":
                ids = seen[path]["ids"] if path in seen else []
                if unquote(anchor) not in ids:
                    problems["links"].append(f"{where}: {href} (no anchor #{anchor})")
    return problems


@pytest.fixture(scope="module")
def chromium(tmp_path_factory):
    from tests.test_browser import Chromium, find_chromium

    exe = find_chromium()
    if exe is None:
        pytest.skip(
            "no Chromium found ($MMDYN_CHROMIUM, chromium, chromium-browser, google-chrome, /usr/bin/chromium): "
            "the docs' browser check needs it; install it with `apt-get install -y chromium` (.ci/run does)"
        )
    b = Chromium(exe, tmp_path_factory.mktemp("chromium-docs"), size=(1024, 768))
    yield b
    b.close()


def test_a_browser_finds_every_page_figure_and_link(site, chromium):
    assert site["proc"].returncode == 0, "the site did not build"
    problems = browse(chromium, site["out"])
    for kind, found in problems.items():
        assert not found, f"{len(found)} broken {kind}:\n" + "\n".join(found[:20])


def test_the_browser_check_catches_broken_images_and_links(chromium, tmp_path):
    """The negative control: a missing image, a missing page and a missing anchor are found."""
    (tmp_path / "index.html").write_text(
        '<html><body><h1 id="top">x</h1><img src="missing.png">'
        '<a href="other.html#nowhere">a</a><a href="gone.html">b</a><a href="#top">c</a></body></html>'
    )
    (tmp_path / "other.html").write_text('<html><body><p id="here">y</p><a href="index.html#top">d</a></body></html>')
    problems = browse(chromium, tmp_path)
    assert problems["images"] == ["index.html: " + (tmp_path / "missing.png").as_uri()]
    assert sorted(problems["links"]) == [
        f"index.html: {(tmp_path / 'gone.html').as_uri()} (no such page)",
        f"index.html: {(tmp_path / 'other.html').as_uri()}#nowhere (no anchor #nowhere)",
    ]

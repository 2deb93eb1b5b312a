"""The front door: README.md fits on a screen and every command in it runs as written in a fresh
copy of the repository; its pictures are the script's, made from the references; `shadelab docs`
builds one page per Markdown file, and every page, opened in a real headless Chromium at 1280 px,
has every link and image resolving, its formulas laid out as MathML and nothing wider than the
window; the student guide's formulas are the code's (5.1.1 with max(N.L, 0)) and its lines are read
from the files, the plain profile's shown and the exact profile's behind a toggle."""

from __future__ import annotations

import html
import os
import re
import shutil
import subprocess
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from shadelab.teach import equations, site

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
# pages other branches add (the layout, mutation and wheel work): a link to one of them may not
# resolve until it exists in docs/; once it does, it is checked like every other
PENDING: set[str] = set()


def readme_commands() -> list[str]:
    """Every line of the README's ```sh blocks: the commands a reader copies (with a comment
    "# exits N ..." where the README says a command exits N as written)."""
    blocks = re.findall(r"^```sh\n(.*?)^```", README.read_text(), re.S | re.M)
    return [line.strip() for b in blocks for line in b.splitlines() if line.strip() and not line.startswith("#")]


def expected_status(command: str) -> tuple[str, int]:
    code, _, comment = command.partition("#")
    m = re.match(r"\s*exits (\d+)", comment)
    return code.strip(), int(m.group(1)) if m else 0


def test_the_readme_fits_on_a_screen_and_shows_the_three_pictures():
    text = README.read_text()
    assert len(text.splitlines()) <= 150, len(text.splitlines())
    pictures = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", text)
    assert pictures == ["docs/images/sphere.png", "docs/images/shadow.png", "docs/images/specular.png"], pictures
    for p in pictures:
        assert (ROOT / p).stat().st_size > 1000, p
    for part in ("Render the scenes from the command line", "Use the image tests in CI", "Learn the chapter",
                 "## Commands"):
        assert part in text, part


@pytest.mark.process
def test_the_pictures_are_the_scripts_from_the_references():
    r = subprocess.run([str(ROOT / ".venv/bin/python"), str(ROOT / "scripts/readme-pictures"), "--check"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_no_measured_figure_is_typed_by_hand():
    """A time, a memory size or a pixel share in prose is the kind of figure that goes stale:
    none in the README or docs/ unless it says the date and the command that measured it (a goal
    or a limit the code sets is not a measurement)."""
    figure = re.compile(r"\b\d+(\.\d+)?\s?(ms|MiB|GiB|KB|MB|GB)\b|\b\d+\.\d+% of (the )?pixels")
    for path in [README, *sorted((ROOT / "docs").glob("*.md"))]:
        if path.name in PENDING:
            continue
        for k, line in enumerate(path.read_text().splitlines(), 1):
            if figure.search(line) and not re.search(r"\d{4}-\d{2}-\d{2}", line):
                assert re.search(r"goal|at most|limit", line), f"{path.name}:{k}: {line.strip()}"


@pytest.fixture(scope="module")
def fresh_copy(tmp_path_factory):
    """The repository's files as a fresh clone has them (tracked and not ignored), with this
    checkout's set-up .venv beside them: the state after `scripts/setup`. The pyproject and
    constraints keep an mtime older than the setup's stamp, so setup does not install again
    (it would install this .venv from the copy)."""
    stamp = ROOT / ".venv" / ".shadelab-installed"
    if not stamp.is_file():
        pytest.fail("the README's commands need the .venv scripts/setup makes (run scripts/setup)")
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    dest = tmp_path_factory.mktemp("clone")
    for name in filter(None, listed):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    (dest / ".venv").symlink_to(ROOT / ".venv")
    before = stamp.stat().st_mtime - 60
    for name in ("pyproject.toml", "constraints.txt"):
        os.utime(dest / name, (before, before))
    return dest


def writes(command: str) -> set[str]:
    """The files a README command makes: its `-o` target, an exercise's stub."""
    words = command.split()
    made = {words[k + 1] for k, w in enumerate(words[:-1]) if w in ("-o", "--output")}
    if words[1:3] == ["exercise", "start"]:
        made.add(f"{words[4] if len(words) > 4 else 'exercises'}/{words[3]}.glsl")
    return made


def reads(command: str) -> set[str]:
    """The files a README command may read: its words, and an exercise's file for `check`."""
    words = command.split()
    if words[1:3] == ["exercise", "check"]:
        return {*words, f"{words[4] if len(words) > 4 else 'exercises'}/{words[3]}.glsl"}
    return set(words)


def prerequisites(command: str) -> list[str]:
    """The earlier README commands whose files `command` reads, first needed first."""
    earlier = [expected_status(c)[0] for c in readme_commands()]
    code = expected_status(command)[0]
    before = earlier[:earlier.index(code)]
    needed = [c for c in before if writes(c) & reads(code)]
    return [p for c in needed for p in prerequisites(c)] + needed


def test_a_readme_command_knows_the_earlier_commands_it_needs():
    by_code = {expected_status(c)[0]: c for c in readme_commands()}
    compare = next(c for c in by_code if " compare " in c and "sphere.png" in c)
    assert prerequisites(compare) == [".venv/bin/shadelab render sphere -o sphere.png"]
    check = next(c for c in by_code if " exercise check " in c)
    assert prerequisites(check) == [".venv/bin/shadelab exercise start lambert"]
    assert prerequisites(".venv/bin/shadelab scenes") == []


def run_readme_line(copy: Path, code: str) -> subprocess.CompletedProcess:
    line = code + (" --collect-only -q" if code == "scripts/test" else "")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTEST", "COV_"))}
    return subprocess.run(["bash", "-c", line], cwd=copy, capture_output=True, text=True, timeout=600, env=env)


@pytest.mark.process
@pytest.mark.parametrize("command", readme_commands())
def test_every_readme_command_runs_as_written(fresh_copy, command):
    """In one fresh copy; a command that reads an earlier one's file runs after that one (run
    here first when it is not there yet, so that any selection of these cases passes).
    `scripts/test` is the suite itself: it runs here with --collect-only, which sets the machine
    up and loads every test module, without running the suite inside itself."""
    code, status = expected_status(command)
    for earlier in prerequisites(command):
        if not all((fresh_copy / f).exists() for f in writes(earlier)):
            r = run_readme_line(fresh_copy, earlier)
            assert r.returncode == dict(map(expected_status, readme_commands())).get(earlier, 0), r.stderr
    for made in writes(code):            # as a fresh copy has it: `exercise start` keeps a file it finds
        (fresh_copy / made).unlink(missing_ok=True)
    r = run_readme_line(fresh_copy, code)
    assert r.returncode == status, f"{command}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr, r.stderr


# ------------------------------------------------------------------ the site

@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    pages = site.build(out)
    return out, pages


def test_the_site_has_a_page_for_every_markdown_file(built):
    out, pages = built
    names = {p.stem for p in pages}
    assert names == {"index", site.EQUATIONS_PAGE} | {p.stem for p in (ROOT / "docs").glob("*.md")}, names
    assert (out / "playground.html").is_file() and (out / "images" / "vectors.svg").is_file()
    for p in pages:
        text = p.read_text()
        assert not re.search(r'(src|href)="(https?:)?//', text), f"{p.name} reaches the network"
        assert "MATHHOLD" not in text and "<!-- shadelab:" not in text, p.name          # every directive filled


def links(page: Path) -> list[str]:
    return [html.unescape(u) for u in re.findall(r'(?:href|src)="([^"]*)"', page.read_text())]


def test_every_link_and_image_resolves(built):
    out, pages = built
    missing = []
    for page in pages:
        for url in links(page):
            u = urlparse(url)
            if u.scheme in ("mailto",):
                continue
            target = page if not u.path else (page.parent / unquote(u.path)).resolve()
            if not target.exists():
                if Path(u.path).name in PENDING and not (ROOT / "docs" / Path(u.path).name).exists():
                    continue
                missing.append(f"{page.name}: {url}")
                continue
            if u.fragment and target.suffix == ".html":
                ids = set(re.findall(r'\bid="([^"]+)"', target.read_text()))
                if u.fragment not in ids:
                    missing.append(f"{page.name}: {url} (no id {u.fragment})")
    assert not missing, missing


@pytest.mark.browser
def test_every_page_in_chromium(built, browser, tmp_path):
    from shadelab.teach.browser import png_pixels
    out, pages = built
    for p in pages:
        page = browser.open(p.as_uri(), 1280, 900)
        attrs = page.evaluate("""new Promise(ok => { const f = () => document.body.dataset.loaded === 'yes'
            ? ok(Object.assign({width: String(document.documentElement.scrollWidth)}, document.body.dataset))
            : setTimeout(f, 50); f(); })""")
        assert int(attrs["images"]) == int(attrs["imagesOk"]), (p.name, attrs["imagesBroken"])
        assert attrs["math"] == attrs["mathLaidOut"], (p.name, attrs)
        assert attrs["fractions"] == attrs["fractionsStacked"], (p.name, attrs)
        assert int(attrs["width"]) <= 1280, (p.name, attrs["width"])
        shot = png_pixels(page.screenshot(1280, 900))
        assert len({tuple(c) for c in shot[::8, ::8].reshape(-1, 3)}) > 8, p.name     # the page drew
        page.close()


def test_the_student_guide_shows_the_codes_formulas_and_lines(built):
    out, _ = built
    md = (ROOT / "docs" / "student-guide.md").read_text()
    ids = re.findall(r"<!-- shadelab:equation (\S+) -->", md)
    assert ids == [e.id for e in equations.EQUATIONS], ids
    for e in equations.EQUATIONS:     # the formula shown above each block is the one the code computes
        m = re.search(r"\$\$([^$]+)\$\$\s*\n\s*<!-- shadelab:equation " + re.escape(e.id) + " -->", md)
        assert m and m.group(1).strip() == e.tex, (e.id, m and m.group(1))
    assert r"\max(N \cdot L, 0)" in next(e.tex for e in equations.EQUATIONS if e.id == "5.1.1")
    page = (out / "student-guide.html").read_text()
    tags = equations.scan()
    for e in equations.EQUATIONS:
        block = re.search(rf'<div class="equation" id="eq-{re.escape(e.id)}">(.*?)</div></div>(?=\s*<)', page, re.S)
        assert block, e.id
        shown, hidden = block.group(1).split("<details>", 1) if "<details>" in block.group(1) else (block.group(1), "")
        for x in tags[e.id]["GLSL"]:
            where = f"{x.file}:{x.line}"
            if x.file.startswith("glsl/exact/"):
                assert where in hidden and where not in shown, where            # behind the toggle
            else:
                assert where in shown, where
                assert html.escape(x.code.strip()) in shown                      # read from the file
    assert "<math" in page and "images/vectors.svg" in page
    for symbol in ("N", "L", "V", "R", "H"):
        assert f"<td><math><mrow><mi>{symbol}</mi></mrow></math></td>" in page, symbol     # the glossary


def test_a_pages_title_is_its_headings_text_escaped_once(tmp_path):
    """The page's <title> and its nav link are the first heading's text (tags dropped), escaped
    once by the template: what the heading shows, not its HTML's entities."""
    root = tmp_path / "repo"
    (root / "docs").mkdir(parents=True)
    (root / "README.md").write_text("# shadelab\n")
    (root / "docs" / "odd.md").write_text('# Rock & <b>roll</b> "x"\n\ntext\n')
    site.build(tmp_path / "out", root=root)
    page = (tmp_path / "out" / "odd.html").read_text()
    assert "<title>Rock &amp; roll &quot;x&quot; - shadelab</title>" in page
    assert '<a href="odd.html" class="here">Rock &amp; roll &quot;x&quot;</a>' in page


def test_glsl_lines_are_read_from_the_files_not_copied():
    """No GLSL statement of glsl/chunks/ sits in the Markdown by hand: the site reads them."""
    from shadelab import shaders
    md = "\n".join(p.read_text() for p in (ROOT / "docs").glob("*.md"))
    for p in (shaders.glsl_dir() / "chunks").glob("*.glsl"):
        for line in p.read_text().splitlines():
            code = line.split("//")[0].strip()
            if code.endswith(";") and len(code) > 20:
                assert code not in md, f"{p.name}: {code}"


def test_docs_command_and_bad_input(tmp_path, capsys):
    from shadelab.cli.main import main
    assert main(["docs", "-o", str(tmp_path / "s")]) == 0
    assert (tmp_path / "s" / "index.html").is_file() and (tmp_path / "s" / f"{site.EQUATIONS_PAGE}.html").is_file()
    (tmp_path / "f").write_text("x")
    assert main(["docs", "-o", str(tmp_path / "f")]) == 2
    assert main(["docs", "-o", str(tmp_path / "t"), "--atlas", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("shadelab: error:") == 2 and "Traceback" not in err


def test_the_tex_subset():
    from shadelab.teach.mathml import mathml
    m = mathml(r"H = \frac{L + V}{|L + V|}")
    assert m.startswith('<math display="block">') and "<mfrac>" in m and m.count("<mi>L</mi>") == 2
    assert "<msub><mi>K</mi><mi>d</mi></msub>" in mathml("K_d")
    with pytest.raises(ValueError):
        mathml(r"\nosuchcommand")


@pytest.mark.slow
def test_an_atlas_run_goes_into_the_site(tmp_path):
    """`shadelab docs --atlas DIR` carries the run, its playground and pictures; the nav links it
    from every page, and every link of the copied atlas resolves in the site."""
    from shadelab import atlas as A
    A._load_modes()
    run = tmp_path / "atlas"
    A.run_atlas(["shadow-colour"], quick=True, out=run, progress=False)
    out = tmp_path / "site"
    pages = site.build(out, atlas=run)
    for p in pages:
        assert 'href="atlas/index.html"' in p.read_text(), p.name
    index = out / "atlas" / "index.html"
    for url in links(index):
        path = urlparse(url).path
        if path:
            assert (index.parent / unquote(path)).is_file(), url

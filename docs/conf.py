"""Sphinx configuration of auxbear's documentation site (``make docs``)."""

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
# the repository's own auxbear (not whatever an environment has installed), and docs/_ext for
# the command-line reference's directive (typer_cli.py)
sys.path[:0] = [str(ROOT), str(DOCS / "_ext")]
os.environ.setdefault("MPLBACKEND", "Agg")

import auxbear  # noqa: E402

project = "auxbear"
author = "the auxbear developers"
copyright = "the auxbear developers"
release = version = auxbear.__version__

extensions = [
    "myst_nb",  # MyST Markdown (myst-parser) and notebooks
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "typer_cli",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
# the notebook runs as the site builds (it is stored without outputs), and an error or a
# failed assertion in any cell fails the build
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
exclude_patterns = ["_build", "_generated", "examples/GALLERY_HEADER.rst", "examples/*.py",
                    "auto_examples/*.ipynb"]  # the gallery's downloads, not pages
templates_path = ["_templates"]
root_doc = "index"
# the pages keep their ASCII as written: "--option", "->", "x" are not typography
smartquotes = False

# --- Markdown (the README's pages move over verbatim) ------------------------------------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# --- API reference -------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
# the docstrings are prose, not all numpydoc sections: render them, check nothing
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False
numpydoc_attributes_as_param_list = True

# nitpicky (-n) catches broken references inside the site; types from other libraries have no
# inventory here (the build is offline), so only auxbear's own targets are checked
nitpick_ignore_regex = [(r"py:.*", r"(?!auxbear\b).*")]
# a validator inside ``Annotated[str, AfterValidator(...)]``: signatures show it as a class
nitpick_ignore = [("py:class", "auxbear.study.schema.check_name_characters")]


def _escape_bars(app, what, name, obj, options, lines):
    """The docstrings write absolute values as ``|x|``, which reStructuredText would read as
    a substitution: escape every bar outside inline literals."""
    for i, line in enumerate(lines):
        parts = line.split("``")
        lines[i] = "``".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(parts))


# --- gallery: examples that run at build time and assert their own results ----------------
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "backreferences_dir": None,
    "doc_module": (),
    "remove_config_comments": True,
    "min_reported_time": 0,
    "reset_modules": ("matplotlib",),
    "matplotlib_animations": False,
}

# --- HTML ----------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"auxbear {release}"
html_theme_options = {
    "navigation_depth": 3,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "navbar_align": "left",
}
html_static_path = ["_static"]
html_css_files = ["wide.css"]
html_last_updated_fmt = None


# --- the validation page: rendered from the test suite's own record ------------------------
VALIDATION_JSON = ROOT / "results" / "validation.json"


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _number(x) -> str:
    return "" if x is None else f"{x:.3g}"


def validation_table() -> str:
    """results/validation.json (written by the tests' ``validation`` fixture) as Markdown,
    or a note that it is missing."""
    import json

    try:
        data = json.loads(VALIDATION_JSON.read_text())
        records = data["records"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        reason = "missing" if isinstance(e, OSError) else f"unreadable ({type(e).__name__})"
        return (
            ":::{warning}\n"
            f"No validation record: `results/validation.json` is {reason}. `make test` writes it "
            "(so does any pytest run of the instrumented tests); then build the docs again.\n"
            ":::\n"
        )
    commits = sorted({r.get("commit", "unknown") for r in records})
    times = sorted({r.get("recorded_utc", "") for r in records})
    lines = [
        f"Produced by the test suite: {len(records)} records, written {data.get('written_utc')} "
        f"(recorded {times[0]} to {times[-1]}), at commit{'s' if len(commits) > 1 else ''} "
        + ", ".join(f"`{c}`" for c in commits) + ".",
        "",
        "| check | error | tolerance | within | measured | unit | against | test (cases) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in sorted(records, key=lambda r: r["test"]):
        verdict = "yes" if r.get("within") else "**no**"
        if not r.get("tests_passed", True):
            verdict += " (test failed)"
        test = r["test"].split("[")[0].removeprefix("tests/").replace("::", " :: ")
        lines.append(
            f"| {_cell(r['name'])} | {_number(r['error'])} | {_number(r['tolerance'])} | "
            f"{verdict} | {_number(r.get('value'))} | {_cell(r.get('unit', ''))} | "
            f"{_cell(r['reference'])} | {test} ({r.get('cases', 1)}) |"
        )
    return "\n".join(lines) + "\n"


def _write_validation_table(app):
    out = DOCS / "_generated" / "validation-table.md"
    text = validation_table()
    if not out.exists() or out.read_text() != text:  # unchanged: no rebuild of the page
        out.parent.mkdir(exist_ok=True)
        out.write_text(text)


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars, priority=400)
    app.connect("builder-inited", _write_validation_table)

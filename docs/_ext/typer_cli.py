"""``.. typer-cli:: module:attribute``: a command-line reference generated from a typer app.

Typer (0.2x) carries its own copy of click, which sphinx-click does not recognise, so this
directive walks the app's command tree itself (``typer.main.get_command``) and writes, for
every command, its usage line, its help text and a table of its arguments and options, each
with the help, type and default that ``--help`` prints. Nothing is typed by hand: a changed
option changes the page at the next build.
"""

from __future__ import annotations

import importlib

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.util.docutils import SphinxDirective


def _load(spec: str):
    module, _, attr = spec.partition(":")
    return getattr(importlib.import_module(module), attr)


def _paragraphs(text: str) -> list[nodes.Node]:
    """Help text as plain paragraphs (no markup is interpreted: ``2**N`` stays ``2**N``)."""
    out = []
    for block in (text or "").strip().split("\n\n"):
        block = " ".join(line.strip() for line in block.splitlines()).strip()
        if block:
            out.append(nodes.paragraph(text=block))
    return out


def _table(rows: list[tuple[str, str]]) -> nodes.table:
    table = nodes.table(classes=["typer-cli-params"])
    group = nodes.tgroup(cols=2)
    table += group
    group += nodes.colspec(colwidth=35)
    group += nodes.colspec(colwidth=65)
    head = nodes.thead()
    group += head
    body = nodes.tbody()
    group += body
    for target, cells in ((head, [("argument or option", "help")]), (body, rows)):
        for left, right in cells:
            row = nodes.row()
            for i, text in enumerate((left, right)):
                entry = nodes.entry()
                entry += nodes.paragraph("", "", nodes.literal(text=text) if i == 0 and target is body else nodes.Text(text))
                row += entry
            target += row
    return table


class TyperCli(SphinxDirective):
    required_arguments = 1
    option_spec = {"prog": directives.unchanged_required}

    def run(self):
        import typer.main

        app = _load(self.arguments[0])
        prog = self.options.get("prog", "cli")
        root = typer.main.get_command(app)
        ctx = root.make_context(prog, [], resilient_parsing=True)
        out = [*_paragraphs(root.help), *self._params(root, ctx)]
        for name in root.list_commands(ctx):
            command = root.get_command(ctx, name)
            if command is None or command.hidden:
                continue
            sub = command.make_context(name, [], resilient_parsing=True, parent=ctx)
            section = nodes.section(ids=[nodes.make_id(f"{prog}-{name}")])
            section += nodes.title(text=f"{prog} {name}")
            usage = command.get_usage(sub).strip()
            section += nodes.literal_block(usage, usage, language="text")
            section += _paragraphs(command.help)
            section += self._params(command, sub)
            self.state.document.note_implicit_target(section, section)
            out.append(section)
        return out

    def _params(self, command, ctx) -> list[nodes.Node]:
        rows = []
        for p in command.params:
            if getattr(p, "hidden", False):
                continue
            if p.param_type_name == "argument":
                rows.append((p.name.upper() + ("" if p.required else " (optional)"), p.help or ""))
                continue
            record = p.get_help_record(ctx)
            if record is not None:
                rows.append((record[0], " ".join(record[1].split())))
        return [_table(rows)] if rows else []


def setup(app):
    app.add_directive("typer-cli", TyperCli)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

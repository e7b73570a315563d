"""The package's layers are a contract (issue #25): a module imports, even lazily, only from
its own layer, the layers below it, and the support modules. Read from the source with
``ast`` (``test_import_graph.import_graph``), so a lazy import inside a function counts.

From the bottom up: the kernel; one trajectory; attractors (orbits, Floquet, the follow-on
to a destination); one case (its start, trajectory and class at its horizon, and the
commands built on one case); execution (pools, Dask, maps, samples, studies); the front
(the Python API, the CLI, the reports). Support modules (the study format, the system
model, rotor descriptions and their models, analysis, storage, the grid geometry of maps)
may be imported by any layer and import none of the layers but the kernel."""

from tests.test_import_graph import import_graph

LAYERS = (  # bottom first; a module belongs to the longest prefix that names it
    ("kernel", ("auxbear.kernel",)),
    ("trajectory", ("auxbear.execution.trajectory", "auxbear.execution.result",
                    "auxbear.execution.watch",
                    "auxbear.rotors.simulate", "auxbear.rotors.integration",
                    "auxbear.rotors.phase_estimate", "auxbear.rotors.sensitivity_measure")),
    ("attractors", ("auxbear.attractors", "auxbear.attractors.periodic",
                    "auxbear.attractors.shooting", "auxbear.attractors.floquet",
                    "auxbear.attractors.orbit_cache", "auxbear.attractors.manifold",
                    "auxbear.attractors.asymptotic", "auxbear.attractors.continuation")),
    ("case", ("auxbear.execution.simulate", "auxbear.execution.levitated",
              "auxbear.attractors.branch", "auxbear.attractors.orbit_file")),
    ("execution", ("auxbear.execution",)),
    ("front", ("auxbear.api", "auxbear.cli", "auxbear.report", "auxbear.__main__")),
)  # fmt: skip
ROOT = "auxbear"  # the package's __init__: the front (it re-exports the API)
SUPPORT = ("auxbear.execution.maps",)  # grid geometry and refinement: runs nothing


def layer_of(module: str) -> int | None:
    """The layer's index, or None for a support module."""
    if module == ROOT:
        return len(LAYERS) - 1
    if module in SUPPORT:
        return None
    best, length = None, -1
    for k, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > length:
                best, length = k, len(p)
    return best


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    wrong = []
    for module, targets in sorted(graph.items()):
        here = layer_of(module)
        ceiling = 0 if here is None else here  # support modules may use the kernel only
        for target in sorted(targets):
            there = layer_of(target)
            if there is not None and there > ceiling:
                name = "support" if here is None else LAYERS[here][0]
                wrong.append(f"{module} ({name}) imports {target} ({LAYERS[there][0]})")
    return wrong


def test_no_module_imports_from_a_layer_above_its_own():
    wrong = upward_imports(import_graph())
    assert not wrong, "imports against the layers:\n" + "\n".join(wrong)


def test_every_layer_has_modules_and_the_contract_can_fail():
    graph = import_graph()
    counts = [sum(layer_of(m) == k for m in graph) for k in range(len(LAYERS))]
    assert all(n >= 1 for n in counts), counts
    assert sum(layer_of(m) is None for m in graph) >= 20  # the support modules
    # the check itself: a kernel module importing a case, or the study format importing a
    # trajectory, is reported
    graph["auxbear.kernel.rk4"].add("auxbear.execution.simulate")
    graph["auxbear.study.resolve"].add("auxbear.execution.trajectory")
    assert upward_imports(graph) == [
        "auxbear.kernel.rk4 (kernel) imports auxbear.execution.simulate (case)",
        "auxbear.study.resolve (support) imports auxbear.execution.trajectory (trajectory)",
    ]

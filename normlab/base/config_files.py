"""Config files as untrusted input: bounded in bytes, in YAML aliases and in every count; no repeated keys.

A sweep config or a ``config.json`` is small text that can ask for unbounded work: a few hundred
bytes of YAML aliases expand to a billion values ("billion laughs"), and ``seeds: 1e9`` asks for
runs no machine holds. So every config normlab reads (``normlab sweep CONFIG``, ``normlab
reproduce --config`` and its flags, ``normlab figure DIR``'s ``config.json``) is bounded by a
:class:`ConfigLimits` before any work starts, and the error for a config over a limit names the
setting and the limit, in one line. The defaults (:data:`DEFAULT_CONFIG_LIMITS`) are far above
any experiment that fits on a cluster; to go further on purpose, pass
``limits=ConfigLimits(max_runs=..., ...)`` to :func:`~normlab.sweeps.sweep_config.load_sweep`,
:func:`~normlab.sweeps.sweep_config.sweep_from_dict` or :func:`~normlab.run.experiments.load_config`.

:func:`parse_json` and :func:`parse_yaml` refuse a key given twice in one mapping (a second
``grid:`` block would silently replace the first), naming the key (and, in YAML, both lines).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, fields

from .checks import check_int, check_number, read_text_file

__all__ = ["ConfigLimits", "DEFAULT_CONFIG_LIMITS", "read_config_text", "parse_json", "parse_yaml"]


@dataclass(frozen=True)
class ConfigLimits:
    """Bounds on what a config may ask for (see the module docstring); each error names its field.

    The counts are upper bounds computed from the settings alone (every episode counted to
    ``max_steps``), so they are checked before anything is planned or allocated.
    """

    max_bytes: int = 2**20
    """Size of a config file (1 MiB; the paper's sweep is a few hundred bytes)."""
    max_yaml_nodes: int = 100_000
    """Values in a YAML config once its aliases are expanded (each alias counts what it stands for)."""
    max_points: int = 10_000
    """Points of a sweep (grid combinations x points); each is checked as a whole experiment."""
    max_tasks: int = 1_000_000
    """Tasks of a sweep (files in ``tasks/``)."""
    max_runs_per_task: int = 10_000
    """``runs_per_task`` of a sweep."""
    max_runs: int = 10_000_000
    """Runs of a sweep (or of ``normlab reproduce``): worlds x teachers x seeds, summed over points."""
    max_seeds: int = 1_000_000
    """``seeds`` of one experiment (runs per condition; Fig. 2: 10)."""
    max_episodes: int = 100_000
    """``episodes`` of a run (Fig. 2: 20)."""
    max_episode_steps: int = 100_000
    """``max_steps``, the step limit of one episode (Fig. 2: 100)."""
    max_run_steps: int = 1_000_000
    """``episodes`` x ``max_steps``: steps of one run at most (Fig. 2: 2,000); a run's curves hold each."""
    max_experiment_steps: float = 1e9
    """Run-steps of one experiment at most (runs x episodes x max_steps; Fig. 2: 320,000): its curves
    are held in memory and written to ``curves.csv`` together (about 100 bytes each)."""
    max_iterations: int = 1000
    """``iterations``: sweeps of Algorithm 1 per plan (paper: 50; the session loader's bound too)."""
    max_instruction_steps: int = 10_000
    """``instruction_steps``: gradient steps per instruction (paper: 100)."""
    max_instruction_batch: int = 100_000
    """``instruction_batch`` (paper: 100)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "max_experiment_steps":
                check_number(v, f"ConfigLimits.{f.name}", 0, low_open=True, finite=False)
            else:
                check_int(v, f"ConfigLimits.{f.name}", 1)

    def check(self, name: str, value: float, what: str, where: str = "", hint: str = "") -> None:
        """A one-line ValueError if ``value`` (``what`` the config asks for) is over the limit ``name``."""
        limit = getattr(self, name)
        if value > limit:
            at = f"{where}: " if where else ""
            raise ValueError(
                f"{at}{what} is {_count(value)}, over the limit {name} = {_count(limit)} "
                f"({hint + '; or ' if hint else ''}raise it on purpose with normlab.ConfigLimits({name}=...))"
            )

    def check_experiment(self, cfg, where: str = "", flags: bool = False) -> None:
        """Every count of an ExperimentConfig (per run, per condition and in all) within the limits.

        ``flags``: name the settings as ``normlab reproduce``'s flags (``--seeds``) rather than as
        config keys (``seeds``). Pure arithmetic on the settings: nothing is planned or allocated.
        """

        def name(setting: str) -> str:
            return "--" + setting.replace("_", "-") if flags else setting

        for limit, setting in (
            ("max_seeds", "seeds"),
            ("max_episodes", "episodes"),
            ("max_episode_steps", "max_steps"),
            ("max_iterations", "iterations"),
            ("max_instruction_steps", "instruction_steps"),
            ("max_instruction_batch", "instruction_batch"),
        ):
            self.check(limit, getattr(cfg, setting), name(setting), where)
        per_run = cfg.episodes * cfg.max_steps
        self.check("max_run_steps", per_run, f"{name('episodes')} x {name('max_steps')} (steps of one run)", where)
        runs = experiment_runs(cfg)
        self.check("max_runs", runs, "worlds x teachers x seeds (runs)", where)
        self.check("max_experiment_steps", runs * per_run, "runs x episodes x max_steps (run-steps at most)", where)


def experiment_runs(cfg) -> int:
    """Runs of an ExperimentConfig: worlds x teachers x seeds (arithmetic)."""
    return len(cfg.worlds) * len(cfg.teacher_labels()) * cfg.seeds


def _count(value) -> str:
    if isinstance(value, float) and not value.is_integer():
        return f"{value:,.6g}"
    return f"{int(value):,}" if abs(value) < 1e15 else f"{float(value):.3g}"


#: The limits used unless others are given.
DEFAULT_CONFIG_LIMITS = ConfigLimits()


def read_config_text(path, where: str, limits: ConfigLimits = DEFAULT_CONFIG_LIMITS) -> str:
    """The UTF-8 text of ``path``, at most ``limits.max_bytes`` long; a one-line ValueError or OSError."""
    return read_text_file(path, where, limits.max_bytes, "ConfigLimits.max_bytes")


class _RepeatedKey(ValueError):
    pass


def _pairs_without_repeats(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise _RepeatedKey(f"key {key!r} is given twice in one object")
        out[key] = value
    return out


def parse_json(text: str, where: str, hint: str = ""):
    """The JSON value of ``text``; a one-line ValueError for bad JSON or a repeated key (naming it)."""
    try:
        return json.loads(text, object_pairs_hook=_pairs_without_repeats)
    except _RepeatedKey as e:
        raise ValueError(f"{where}: {e}") from None
    except (json.JSONDecodeError, RecursionError, ValueError) as e:
        raise ValueError(f"{where} is not JSON ({getattr(e, 'msg', e)}){hint}") from None


_MERGE = "tag:yaml.org,2002:merge"
_loader_class = None


def _loader():
    """A SafeLoader (libyaml's when there) that refuses repeated keys and reads 1e-3 as a number."""
    global _loader_class
    if _loader_class is None:
        import yaml

        base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

        class Loader(base):
            def construct_mapping(self, node, deep=False):
                if isinstance(node, yaml.MappingNode):
                    first: dict = {}
                    for key_node, _ in node.value:
                        if key_node.tag == _MERGE or not isinstance(key_node, yaml.ScalarNode):
                            continue  # merged keys may be overridden; a complex key fails in the base
                        key = self.construct_object(key_node)
                        if key in first:
                            raise _RepeatedKey(
                                f"key {key!r} is given twice in one mapping, at lines {first[key]} "
                                f"and {key_node.start_mark.line + 1}"
                            )
                        first[key] = key_node.start_mark.line + 1
                return super().construct_mapping(node, deep)

        # YAML 1.1 reads 1e-3 as a string; a sweep of learning rates means the number
        Loader.add_implicit_resolver(
            "tag:yaml.org,2002:float",
            re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
            list("-+0123456789"),
        )
        _loader_class = Loader
    return _loader_class


def _expanded_size(root, limit: int, where: str) -> int:
    """Nodes under ``root`` with every alias expanded, counted without expanding (each shared node once)."""
    import yaml

    sizes: dict[int, int] = {}
    on_path: set[int] = set()
    stack = [(root, False)]
    while stack:  # post-order, iterative: a deep file cannot exhaust Python's stack here
        node, children_done = stack.pop()
        key = id(node)
        if key in sizes:
            continue
        if isinstance(node, yaml.ScalarNode):
            children = []
        elif isinstance(node, yaml.SequenceNode):
            children = list(node.value)
        else:
            children = [n for pair in node.value for n in pair]
        if not children_done:
            if key in on_path:
                raise ValueError(f"{where}: an alias refers to a value that holds it (a recursive YAML alias)")
            on_path.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in children if id(c) not in sizes)
            continue
        on_path.discard(key)
        sizes[key] = 1 + sum(sizes[id(c)] for c in children)
        if sizes[key] > limit:
            raise ValueError(
                f"{where}: its YAML expands to more than the limit max_yaml_nodes = {limit:,} values "
                "(aliases repeat what they refer to; raise it on purpose with normlab.ConfigLimits(max_yaml_nodes=...))"
            )
    return sizes[id(root)]


def parse_yaml(text: str, where: str, limits: ConfigLimits = DEFAULT_CONFIG_LIMITS):
    """The YAML value of ``text`` (one document), its expanded size bounded before it is built.

    A one-line ValueError for bad YAML (with its line), a repeated key, a recursive alias, or
    more than ``limits.max_yaml_nodes`` values once aliases are expanded.
    """
    try:
        import yaml
    except ImportError:  # pragma: no cover - PyYAML is pinned in requirements.txt
        raise ValueError(f"{where}: reading YAML needs PyYAML (pip install 'normlab[cluster]'), or give JSON") from None
    loader = _loader()(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node, limits.max_yaml_nodes, where)
        return loader.construct_document(node)
    except _RepeatedKey as e:
        raise ValueError(f"{where}: {e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise ValueError(f"{where} is not YAML{at} ({getattr(e, 'problem', None) or e})") from None
    except RecursionError:
        raise ValueError(f"{where} is not YAML that normlab reads (nested too deeply)") from None
    finally:
        loader.dispose()

"""Graphviz DOT for controllers and counterstrategies, labelled in the spec's words."""

from __future__ import annotations

from semplan.synthesis.controller import ExplicitController, describe_state


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _graph(name: str, nodes: list[tuple[int, str, bool]], edges: list[tuple[int, int, str]]) -> str:
    lines = [f"digraph {_quote(name or 'controller')} {{", "  rankdir=LR;", "  node [shape=box, fontsize=10];"]
    for node_id, label, initial in nodes:
        style = ", penwidth=2" if initial else ""
        lines.append(f"  s{node_id} [label={_quote(label)}{style}];")
        if initial:  # the usual automaton mark: an arrow from nowhere into each initial state
            lines.append(f"  start{node_id} [shape=point, label=\"\"];")
            lines.append(f"  start{node_id} -> s{node_id};")
    for src, dst, label in edges:
        lines.append(f"  s{src} -> s{dst}" + (f" [label={_quote(label)}, fontsize=8];" if label else ";"))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _goal_text(spec, index: int) -> str:
    goals = spec.sys_liveness
    if index < len(goals) and goals[index].text:
        return f"goal {index + 1}: {goals[index].text}"
    return f"goal {index + 1}"


def controller_to_dot(controller: ExplicitController) -> str:
    """States show where the robot is, what it does and senses, and the goal it pursues; initial states are bold, with an arrow from a point."""
    spec = controller.spec
    initial = set(controller.initial_ids)
    nodes = []
    for s in controller.states:
        words = describe_state(spec, s.values)
        nodes.append((s.id, f"{s.id}\n" + "\n".join(words) + f"\n({_goal_text(spec, s.goal)})", s.id in initial))
    return _graph(spec.name, nodes, _labelled_edges(controller))


def _labelled_edges(controller: ExplicitController) -> list[tuple[int, int, str]]:
    """One edge per pair of states, labelled with the input cubes that lead there (none: every input does).

    A concrete machine's cube names every input, which its target shows
    already: its edges stay unlabelled.
    """
    labels: dict[tuple[int, int], list[str]] = {}
    for src, transitions in controller.transitions.items():
        for t in transitions:
            labels.setdefault((src, t.target), []).append(t.words(controller.spec))
    if controller.is_concrete():
        return [(src, dst, "") for src, dst in labels]
    return [(src, dst, " | ".join(cubes)) for (src, dst), cubes in labels.items()]


def counterstrategy_to_dot(counter) -> str:
    """The environment's strategy: each state also names the goal it blocks and the assumption it works on."""
    spec = counter.spec
    initial = set(counter.initial_ids)
    nodes = []
    for s in counter.states:
        words = describe_state(spec, s.values)
        label = f"{s.id}\n" + "\n".join(words) + f"\n(blocks {_goal_text(spec, s.goal)})"
        nodes.append((s.id, label, s.id in initial))
    edges = [(src, dst, "") for src, dsts in counter.successors.items() for dst in dsts]
    return _graph(f"counterstrategy {spec.name}".strip(), nodes, edges)

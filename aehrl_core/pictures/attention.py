"""The HCA attention heat map of one option (the paper's Fig. 5)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from aehrl_core.errors import AehrlError
from aehrl_core.pictures.figure import Picture, pyplot, save


ATTRIBUTES = ("humans", "robots", "tasks")


def attention_map(context, attention: dict[str, dict[str, Any]], option: str, path: str | Path, *,
                  attribute: str = "humans", head: int | str = "mean") -> Picture:
    """The HCA heat map of one option (the paper's Fig. 5): rows = ``attribute``'s entities, columns = fused tokens.

    Shapes: attention[option][attribute] (H, n_a, F) -> matrix (n_a, F), F = humans + robots + tasks.
    ``head`` is ``"mean"`` (over heads) or a head index.
    """
    if option not in attention:
        have = ", ".join(attention) or "none"
        raise AehrlError(f"option '{option}' has no attention weights (its encoder is not attention-based or it "
                         f"does not exist); options with attention: {have}")
    if attribute not in attention[option]:
        raise AehrlError(f"attribute '{attribute}' has no attention in option '{option}' "
                         f"(known: {', '.join(attention[option])})")
    weights = attention[option][attribute].detach().cpu().double()
    ids = {"humans": [h.id for h in context.humans], "robots": [r.id for r in context.robots],
           "tasks": [t.id for t in context.tasks]}
    rows = ids[attribute]
    cols = ids["humans"] + ids["robots"] + ids["tasks"]
    if weights.dim() != 3 or tuple(weights.shape[1:]) != (len(rows), len(cols)):
        raise AehrlError(f"attention of '{option}'/{attribute} has shape {tuple(weights.shape)}, expected "
                         f"(heads, {len(rows)}, {len(cols)}) for this context: made for another context?")
    heads = weights.shape[0]
    if head == "mean":
        matrix, which = weights.mean(0), f"mean of {heads} heads"
    else:
        if isinstance(head, str) and not head.lstrip("-").isdigit():
            raise AehrlError(f"head '{head}': use 'mean' or a head index 0..{heads - 1}")
        index = int(head)
        if not 0 <= index < heads:
            raise AehrlError(f"head {index} does not exist: option '{option}' has {heads} heads (0..{heads - 1})")
        matrix, which = weights[index], f"head {index}"
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(min(18, 2.5 + 0.2 * len(cols)), min(14, 1.8 + 0.3 * len(rows))))
    image = ax.imshow(matrix.numpy(), aspect="auto", cmap="viridis")
    for edge in (len(ids["humans"]), len(ids["humans"]) + len(ids["robots"])):
        ax.axvline(edge - 0.5, color="white", lw=1.2)
    font = 8 if len(cols) <= 30 else 5
    ax.set_xticks(range(len(cols)), cols, rotation=90, fontsize=font)
    ax.set_yticks(range(len(rows)), rows, fontsize=8 if len(rows) <= 30 else 5)
    ax.set_xlabel("fused tokens (humans, robots, tasks)")
    ax.set_title(f"option '{option}': attention of {attribute} ({which})")
    fig.colorbar(image, ax=ax, fraction=0.03, pad=0.01)
    fig.tight_layout()
    return Picture(save(fig, path), {"rows": rows, "cols": cols, "matrix": matrix.tolist()})

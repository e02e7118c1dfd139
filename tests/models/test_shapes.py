"""Shapes at every module border (STYLE: each tensor-taking function says ``Shapes: ...`` and asserts them).

The sizes are chosen pairwise different (B=3 contexts, k=2 humans, i=4 robots, j=6 POIs, d=8) so a
transposed or swapped axis cannot pass by accident.
"""

from __future__ import annotations

import inspect

import pytest
import torch

from aehrl_core.models import candidates, encoders, hierarchy
from aehrl_core.models.policies import gru as policy
from aehrl_core.models.action_embedding import ActionEmbedding
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.embedding import RecurrentEmbedding
from aehrl_core.models.encoders import mean_pool
from aehrl_core.models.encoders.cross_attention import CrossAttentionEncoder
from aehrl_core.models.encoders.hca import AttentionConfig, AttributeAttention, HCAEncoder
from aehrl_core.models.encoders.pooling import PoolingEncoder
from aehrl_core.models.policies.gru import GRUPolicy
from aehrl_core.models.shapes import check
from aehrl_core.train.ppo import normalise, ppo_loss, value_loss

B, K, I, J, D = 3, 2, 4, 6, 8
F = K + I + J
N = {"humans": K, "robots": I, "tasks": J}


@pytest.fixture(scope="module")
def fields(setting_a):
    return {f.name: f for f in setting_a.decision_fields}


@pytest.fixture(scope="module")
def small_batch(setting_a) -> ContextBatch:
    g = torch.Generator().manual_seed(0)
    dims = setting_a.feature_dims()
    return ContextBatch(torch.rand(B, K, dims["humans"], generator=g), torch.rand(B, I, dims["robots"], generator=g),
                        torch.rand(B, J, dims["tasks"], generator=g), torch.rand(B, J, 2, generator=g))


def tokens(seed: int = 1) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return {a: torch.randn(B, n, D, generator=g) for a, n in N.items()}


def decisions(fields, names, seed: int = 2) -> dict[str, torch.Tensor]:
    """Random valid index arrays (B, j) for the named fields."""
    g = torch.Generator().manual_seed(seed)
    out = {}
    for name in names:
        f = fields[name]
        out[name] = torch.randint(0, N[f.candidates] + (1 if f.token else 0), (B, J), generator=g)
    return out


# -- the convention itself ---------------------------------------------------------------------

def test_every_tensor_taking_class_and_function_documents_its_shapes():
    documented = [RecurrentEmbedding, AttributeAttention, HCAEncoder, CrossAttentionEncoder, PoolingEncoder,
                  ActionEmbedding, GRUPolicy, hierarchy.HierarchicalPolicy, ContextBatch, encoders.EncoderOut,
                  policy.DecodeOut, hierarchy.PolicyOut, mean_pool, candidates.gather_rows,
                  candidates.entity_onehot, candidates.FieldTokens.candidates, policy.teacher_loads,
                  normalise, ppo_loss, value_loss]
    missing = [obj.__qualname__ for obj in documented if "Shapes:" not in (inspect.getdoc(obj) or "")]
    assert not missing, f"no 'Shapes:' line in the docstring of {missing}"


def test_check_names_the_tensor_and_both_shapes():
    assert check(torch.zeros(3, 4), 3, None).shape == (3, 4)
    with pytest.raises(ValueError, match=r"^values: expected shape \(3\), got \(3, 1\)$"):
        check(torch.zeros(3, 1), 3, name="values")
    with pytest.raises(ValueError, match=r"expected shape \(3, \*, 8\), got \(3, 2, 7\)"):
        check(torch.zeros(3, 2, 7), 3, None, 8)


# -- each module's outputs ---------------------------------------------------------------------

def test_recurrent_embedding_gives_one_d_token_per_entity(setting_a, small_batch):
    out = RecurrentEmbedding(setting_a.feature_dims(), D)(small_batch)
    assert {a: tuple(t.shape) for a, t in out.items()} == {a: (B, n, D) for a, n in N.items()}


@pytest.mark.parametrize("encoder_cls", [HCAEncoder, CrossAttentionEncoder])
def test_attention_encoders_keep_token_shapes_and_pool_to_d(encoder_cls):
    enc = encoder_cls(D, AttentionConfig(heads=2))
    a_pre = torch.randn(B, F, D) if encoder_cls.uses_predecessors else None
    out = enc(tokens(), a_pre, return_attention=True)
    assert {a: tuple(t.shape) for a, t in out.c.items()} == {a: (B, n, D) for a, n in N.items()}
    assert out.c_w.shape == (B, D)
    assert {a: tuple(w.shape) for a, w in out.attention.items()} == {a: (B, 2, n, F) for a, n in N.items()}
    assert enc(tokens(), a_pre).attention is None


def test_head_dim_sets_the_inner_width_not_the_output():
    enc = HCAEncoder(D, AttentionConfig(heads=3, head_dim=5))
    assert enc.blocks["tasks"].w_q.weight.shape == (15, D)
    out = enc(tokens(), torch.randn(B, F, D), return_attention=True)
    assert out.c["tasks"].shape == (B, J, D) and out.attention["robots"].shape == (B, 3, I, F)


def test_pooling_encoder_passes_tokens_through_and_means_the_means():
    x = tokens()
    out = PoolingEncoder(D)(x, None, return_attention=True)
    assert all(out.c[a] is x[a] for a in N)
    assert out.attention is None
    want = (x["humans"].mean(1) + x["robots"].mean(1) + x["tasks"].mean(1)) / 3
    assert torch.allclose(out.c_w, want, atol=1e-6)


def test_action_embedding_has_one_row_per_fused_token(fields):
    emb = ActionEmbedding([fields["robot"], fields["nav"]], D)
    a_pre = emb(tokens(), decisions(fields, ["robot", "nav"]))
    assert a_pre.shape == (B, F, D)


def test_action_embedding_rows_of_unnamed_entities_are_zero(fields):
    """A robot no task was given to, and every human when nav is 'auto' everywhere, get zero rows."""
    emb = ActionEmbedding([fields["robot"], fields["nav"]], D)
    chosen = {"robot": torch.zeros(B, J, dtype=torch.long), "nav": torch.zeros(B, J, dtype=torch.long)}
    a_pre = emb(tokens(), chosen)
    humans, robots, tasks = a_pre.split([K, I, J], dim=1)
    assert humans.abs().max() == 0
    assert robots[:, 1:].abs().max() == 0
    # robot 0 has every task: its row is the mean of the task rows plus their sum scaled by robots / tasks
    assert torch.allclose(robots[:, 0], tasks.mean(dim=1) + tasks.sum(dim=1) * (I / J), atol=1e-5)
    paper = ActionEmbedding([fields["robot"], fields["nav"]], D, paper=True)(tokens(), chosen)
    assert torch.allclose(paper[:, K], paper[:, K + I:].mean(dim=1), atol=1e-6)  # the paper: the mean alone


def test_gru_policy_sampling_and_teacher_forced_shapes(fields):
    pol = GRUPolicy(D, [fields["robot"], fields["detect"]])
    c, c_w, xy = tokens(), torch.randn(B, D), torch.rand(B, J, 2)
    sampled = pol(c, c_w, xy, generator=torch.Generator().manual_seed(0))
    assert {n: tuple(a.shape) for n, a in sampled.actions.items()} == {"robot": (B, J), "detect": (B, J)}
    assert all(a.dtype == torch.long for a in sampled.actions.values())
    assert sampled.actions["robot"].max() < I and sampled.actions["detect"].max() <= K  # detect: onboard + humans
    assert sampled.logp.shape == sampled.entropy.shape == (B, J, 2)
    scored = pol(c, c_w, xy, sampled.actions)
    assert scored.logp.shape == scored.entropy.shape == (B, J, 2)
    greedy = pol(c, c_w, xy, greedy=True)
    assert greedy.logp.shape == (B, J, 2)


@pytest.mark.parametrize("name", ["aehrl4", "aehrl2", "hrl3", "atrl", "examples/aehrl4_all_predecessors"])
def test_hierarchical_policy_output_shapes(build, small_batch, name):
    pol = build(name)
    out = pol(small_batch, generator=torch.Generator().manual_seed(0))
    assert {f: tuple(a.shape) for f, a in out.actions.items()} == {f: (B, J) for f in
                                                                   ("robot", "nav", "capture", "detect")}
    widths = [len(o.fields) for o in pol.config.options]
    assert [tuple(t.shape) for t in out.logp] == [(B, J, w) for w in widths]
    assert [tuple(t.shape) for t in out.entropy] == [(B, J, w) for w in widths]
    assert out.values.shape == (B, len(widths))
    assert out.attention is None
    scored = pol(small_batch, out.actions)
    assert [tuple(t.shape) for t in scored.logp] == [(B, J, w) for w in widths]
    assert scored.values.shape == (B, len(widths))


# -- a (B, 1) where (B,) belongs fails loudly --------------------------------------------------

def test_a_b1_advantage_or_value_is_refused_by_the_ppo_functions(build, small_batch):
    pol = build("aehrl4")
    out = pol(small_batch, generator=torch.Generator().manual_seed(0))
    reward = torch.rand(B)
    value = out.values[:, 0]  # (B,): the first option's value head
    assert value_loss(value, reward).shape == ()
    with pytest.raises(ValueError, match=r"values: expected shape \(3\), got \(3, 1\)"):
        value_loss(out.values[:, :1], reward)
    with pytest.raises(ValueError, match=r"returns: expected shape \(3\), got \(3, 1\)"):
        value_loss(value, reward.unsqueeze(-1))
    adv = reward - value
    logp = out.logp[0].detach()
    loss, _, _ = ppo_loss(logp, logp, adv.detach(), clip=0.2)
    assert loss.shape == ()
    with pytest.raises(ValueError, match=r"advantages: expected shape \(3\), got \(3, 1\)"):
        ppo_loss(logp, logp, adv.detach().unsqueeze(-1), clip=0.2)
    with pytest.raises(ValueError, match=r"advantages: expected shape \(3\), got \(3, 1\)"):
        normalise(adv.detach().unsqueeze(-1))
    with pytest.raises(ValueError, match="log-probs"):
        ppo_loss(logp, logp.squeeze(-1), adv.detach(), clip=0.2)


def test_misshaped_inputs_are_refused_at_the_module_border(fields, build, small_batch):
    x = tokens()
    with pytest.raises(ValueError, match=r"a_pre: expected shape \(3, 12, 8\), got \(3, 11, 8\)"):
        HCAEncoder(D)(x, torch.randn(B, F - 1, D))
    with pytest.raises(ValueError, match=r"decisions\[robot\]: expected shape \(3, 6\), got \(3, 6, 1\)"):
        ActionEmbedding([fields["robot"]], D)(x, {"robot": torch.zeros(B, J, 1, dtype=torch.long)})
    pol = GRUPolicy(D, [fields["robot"]])
    with pytest.raises(ValueError, match=r"c_w: expected shape \(3, 8\), got \(3, 1, 8\)"):
        pol(x, torch.randn(B, 1, D), torch.rand(B, J, 2))
    with pytest.raises(ValueError, match=r"task_xy: expected shape \(3, 6, 2\), got \(3, 2, 6\)"):
        pol(x, torch.randn(B, D), torch.rand(B, 2, J))
    with pytest.raises(ValueError, match=r"actions\[robot\]: expected shape \(3, 6\), got \(3, 6, 1\)"):
        pol(x, torch.randn(B, D), torch.rand(B, J, 2), {"robot": torch.zeros(B, J, 1, dtype=torch.long)})
    actions = {f: torch.zeros(B, J - 1, dtype=torch.long) for f in fields}
    with pytest.raises(ValueError, match=r"actions\[robot\]: expected shape \(3, 6\), got \(3, 5\)"):
        build("aehrl4")(small_batch, actions)

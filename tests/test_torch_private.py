"""Each private torch operation of `curgen.teachers.torch_private` against its public counterpart: a torch upgrade
that renames one or changes what it computes fails here, by name."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")

from curgen.teachers import torch_private  # noqa: E402


def tensors(seed: int = 0) -> list[torch.Tensor]:
    generator = torch.Generator().manual_seed(seed)
    return [torch.randn(shape, generator=generator) for shape in ((3, 4), (5,), (2, 2, 2))]


def test_foreach_norm_is_each_tensors_l2_norm():
    found = torch_private.foreach_norm(tensors())
    assert all(n.dim() == 0 for n in found)
    for n, t in zip(found, tensors(), strict=True):
        assert torch.allclose(n, torch.linalg.vector_norm(t), rtol=1e-6, atol=0)


def test_foreach_mul_add_and_copy_act_in_place():
    values, factors = tensors(), [torch.tensor(2.0), torch.tensor(-0.5), torch.tensor(3.0)]
    torch_private.foreach_mul_(values, factors)
    assert all(torch.equal(v, t * f) for v, t, f in zip(values, tensors(), factors, strict=True))
    torch_private.foreach_add_(values, 1.0)
    assert all(torch.equal(v, t * f + 1.0) for v, t, f in zip(values, tensors(), factors, strict=True))
    targets = [torch.zeros_like(t) for t in tensors()]
    torch_private.foreach_copy_(targets, tensors(1))
    assert all(torch.equal(a, b) for a, b in zip(targets, tensors(1), strict=True))


def test_fused_adam_is_torchs_fused_adam_bit_for_bit():
    params = [t.clone().requires_grad_(True) for t in tensors()]
    reference = [t.clone().requires_grad_(True) for t in tensors()]
    optimiser = torch.optim.Adam(reference, lr=5e-4, eps=1e-8, fused=True)
    exp_avg = [torch.zeros_like(p) for p in params]
    exp_avg_sq = [torch.zeros_like(p) for p in params]
    steps = [torch.zeros((), dtype=torch.float32) for _ in params]
    for step in range(3):
        grads = tensors(10 + step)
        for p, r, g in zip(params, reference, grads, strict=True):
            p.grad, r.grad = g.clone(), g.clone()
        optimiser.step()
        with torch.no_grad():
            torch_private.foreach_add_(steps, 1.0)
            torch_private.fused_adam_(params, [p.grad for p in params], exp_avg, exp_avg_sq, steps, 5e-4, 0.9,
                                      0.999, 1e-8)
    assert all(torch.equal(p, r) for p, r in zip(params, reference, strict=True))

"""The private torch operations the DQN teacher's hot path uses, in one place.

torch's ``_foreach_*`` kernels and its fused CPU Adam kernel (``_fused_adam_``) do in one call what the public
API does in a Python loop over a network's tensors, which at these sizes is most of an update's time. They are
private: their names and signatures may change with any torch release (torch is pinned, pyproject.toml). Every
use goes through this module, and tests/test_torch_private.py checks each against its public counterpart, so an
upgrade that changes one fails there, with the name of the operation, rather than deep inside a teacher.
"""

from __future__ import annotations

import torch


def foreach_norm(tensors: list[torch.Tensor]) -> list[torch.Tensor]:
    """The L2 norm of each tensor, a 0-d tensor each: ``torch.linalg.vector_norm`` of each, in one kernel."""
    return list(torch._foreach_norm(tensors))


def foreach_mul_(tensors: list[torch.Tensor], factors: list[torch.Tensor] | tuple[torch.Tensor, ...]) -> None:
    """Multiply each tensor in place by its 0-d factor."""
    torch._foreach_mul_(tensors, factors)


def foreach_add_(tensors: list[torch.Tensor], value: float) -> None:
    """Add ``value`` to each tensor in place."""
    torch._foreach_add_(tensors, value)


def foreach_copy_(targets: list[torch.Tensor], sources: list[torch.Tensor]) -> None:
    """Copy each source into its target in place (same shapes and dtypes)."""
    torch._foreach_copy_(targets, sources)


def fused_adam_(params: list[torch.Tensor], grads: list[torch.Tensor], exp_avg: list[torch.Tensor],
                exp_avg_sq: list[torch.Tensor], steps: list[torch.Tensor], lr: float, beta1: float, beta2: float,
                eps: float) -> None:
    """One Adam step in place over the lists (no weight decay, no amsgrad, not maximising): the arithmetic of
    ``torch.optim.Adam(..., fused=True)``; ``steps`` hold each parameter's step number, counting this one."""
    torch._fused_adam_(params, grads, exp_avg, exp_avg_sq, [], steps, lr=lr, beta1=beta1, beta2=beta2,
                       weight_decay=0.0, eps=eps, amsgrad=False, maximize=False, grad_scale=None, found_inf=None)

"""graspd's synthesis objective inside PyTorch (the `torch` extra; docs/plots.md#graspd-inside-pytorch):
a torch.autograd.Function around graspd.GraspEnergy.value_and_grad, so a learning pipeline can
use the differentiable energy as a loss or a refinement step.

    import graspd, graspd.torch
    E = graspd.GraspEnergy(hand, obj)
    x = torch.tensor(E.initial_params([0, 1]), requires_grad=True)   # (B, E.num_params)
    total = graspd.torch.energy(x, E, r=0.0)                         # (B,)
    total.sum().backward()                                           # x.grad: the C++ adjoint

The values and gradients are the C++ core's, computed in double precision on the CPU; float32
inputs are converted and the results returned as float32. No double backward (the gradient is
not itself differentiable).

This module is graspd.torch; its own `import torch` is an absolute import of PyTorch (Python 3
has no implicit relative imports), and `import graspd` does not import it (graspd.torch is loaded
on first use)."""

from __future__ import annotations

import numpy as np
import torch

from ._capi import GraspdError

__all__ = ["GraspEnergy", "energy"]

_DTYPES = (torch.float32, torch.float64)


class GraspEnergy(torch.autograd.Function):
    """total = GraspEnergy.apply(params, energy, weights, r): params (B, num_params) or
    (num_params,) float32/float64 CPU tensor (graspd.GraspEnergy.layout: base position [m],
    quaternion (x, y, z, w), joints [rad or m], prescribed forces [N]); energy: a
    graspd.GraspEnergy; weights: None (its defaults) or len(TERMS) numbers (not differentiated);
    r [m]: the coarse-to-fine radius. Returns (total (B,) or (), terms (B, len(TERMS)) or
    (len(TERMS),)), both of params' dtype; terms carry no gradient."""

    @staticmethod
    def forward(ctx, params, energy, weights=None, r=None):
        x = _check(params, energy)
        w = None if weights is None else np.asarray(
            weights.detach().cpu().numpy() if isinstance(weights, torch.Tensor) else weights, dtype=np.float64)
        terms, total, grad = energy.value_and_grad(x, w, r=None if r is None else float(r))
        ctx.save_for_backward(torch.from_numpy(np.asarray(grad)).to(params.dtype))
        terms_t = torch.from_numpy(np.asarray(terms)).to(params.dtype)
        ctx.mark_non_differentiable(terms_t)
        return torch.as_tensor(total, dtype=params.dtype), terms_t

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx, grad_total, _grad_terms):
        (g,) = ctx.saved_tensors
        scale = grad_total.to(g.dtype)
        return (scale.unsqueeze(-1) * g if g.ndim == 2 else scale * g), None, None, None


def energy(params, energy, weights=None, r=None, return_terms=False):
    """The weighted total (B,) (or () for one parameter vector) of graspd.GraspEnergy `energy`
    at params, differentiable with respect to params; with return_terms also the terms
    (B, len(TERMS)) in the order of graspd.TERMS, without gradient."""
    total, terms = GraspEnergy.apply(params, energy, weights, r)
    return (total, terms) if return_terms else total


def _check(params, energy):
    """params as a C-contiguous float64 numpy array, or a GraspdError that says what is wrong."""
    if not isinstance(params, torch.Tensor):
        raise GraspdError(f"params: expected a torch.Tensor, got {type(params).__name__}")
    if params.dtype not in _DTYPES:
        raise GraspdError(f"params: expected a float32 or float64 tensor, got {params.dtype}")
    if params.device.type != "cpu":
        raise GraspdError(f"params: graspd.torch runs on the CPU; the tensor is on {params.device} "
                          f"(move it with .cpu())")
    if not hasattr(energy, "value_and_grad") or not hasattr(energy, "num_params"):
        raise GraspdError(f"energy: expected a graspd.GraspEnergy, got {type(energy).__name__}")
    n = energy.num_params
    if params.ndim not in (1, 2) or params.shape[-1] != n:
        raise GraspdError(f"params: expected shape (B, {n}) or ({n},) (graspd.GraspEnergy.num_params), "
                          f"got {tuple(params.shape)}")
    return np.ascontiguousarray(params.detach().numpy(), dtype=np.float64)


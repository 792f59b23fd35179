"""graspd.torch: the synthesis objective as a torch.autograd.Function (gradcheck in double
precision on a small hand, float32, batches, a refinement step, bad input); skipped without torch."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd

torch = pytest.importorskip("torch")
import graspd.torch as gt  # noqa: E402

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def energy():
    hand = graspd.Hand.from_urdf(str(DATA / "three_finger_hand.urdf"), n_points=12)
    obj = graspd.Object.from_mesh(trimesh.creation.icosphere(2, 0.03), resolution=32)
    E = graspd.GraspEnergy(hand, obj, contact=graspd.ContactParams(alpha=0.0))  # alpha 0: the exact gradient
    x = E.initial_params([1, 2], approach_distance=0.0)
    x[:, E.layout["forces"]] = np.random.default_rng(0).uniform(0.1, 1.0, (2, hand.num_points))
    return E, x


def test_gradcheck_double(energy):
    E, x0 = energy
    x = torch.tensor(x0, requires_grad=True)
    w = [1.0, 0.7, 0.05, 1.0, 0.4, 0.0]
    total, terms = gt.energy(x, E, w, 0.01, return_terms=True)
    assert total.shape == (2,) and terms.shape == (2, len(graspd.TERMS)) and not terms.requires_grad
    assert terms[:, 0].min() > 0 and terms[:, 1].min() > 0  # task and phys are live: the check means something
    assert torch.allclose(total, terms @ torch.tensor(w, dtype=torch.float64))
    assert torch.autograd.gradcheck(lambda p: gt.energy(p, E, w, 0.01), (x,), eps=1e-7, atol=1e-6, rtol=1e-4)


def test_float32_single_vector_and_numpy_agree(energy):
    E, x0 = energy
    x = torch.tensor(x0[0], dtype=torch.float32, requires_grad=True)
    total = gt.energy(x, E, r=0.01)
    assert total.dtype == torch.float32 and total.shape == ()
    (2.0 * total).backward()
    _, t_np, g_np = E.value_and_grad(x.detach().double().numpy(), r=0.01)
    assert x.grad.dtype == torch.float32 and x.grad.shape == x.shape
    assert float(total.detach()) == pytest.approx(t_np, rel=1e-6)
    assert np.allclose(x.grad.numpy(), 2.0 * g_np, rtol=1e-5, atol=1e-6 * np.abs(g_np).max())


def test_a_few_adam_steps_lower_the_energy(energy):
    E, x0 = energy
    x = torch.tensor(x0, requires_grad=True)
    opt = torch.optim.Adam([x], lr=5e-3)
    first = None
    for _ in range(25):
        opt.zero_grad()
        loss = gt.energy(x, E).sum()
        first = float(loss.detach()) if first is None else first
        loss.backward()
        opt.step()
    assert float(gt.energy(x, E).sum().detach()) < first - 2e-3


def test_bad_input_raises_graspd_error(energy):
    E, x0 = energy
    with pytest.raises(graspd.GraspdError, match=rf"expected shape \(B, {E.num_params}\)"):
        gt.energy(torch.zeros(2, E.num_params - 1, dtype=torch.float64), E)
    with pytest.raises(graspd.GraspdError, match="expected shape"):
        gt.energy(torch.zeros(1, 2, E.num_params, dtype=torch.float64), E)
    with pytest.raises(graspd.GraspdError, match="float32 or float64"):
        gt.energy(torch.zeros(E.num_params, dtype=torch.int64), E)
    with pytest.raises(graspd.GraspdError, match="graspd.GraspEnergy"):
        gt.energy(torch.tensor(x0), "not an energy")
    with pytest.raises(graspd.GraspdError, match="not finite"):
        gt.energy(torch.full((E.num_params,), float("nan"), dtype=torch.float64), E)
    with pytest.raises(graspd.GraspdError, match="weights"):
        gt.energy(torch.tensor(x0), E, [1.0, 2.0])


def test_graspd_torch_is_lazy_and_shadows_nothing():
    code = ("import sys, graspd; assert 'torch' not in sys.modules, 'import graspd imported torch'; "
            "import torch, graspd.torch as gt; assert torch.__file__ != gt.__file__ and hasattr(torch, 'autograd'); "
            "assert graspd.torch is gt and gt.GraspEnergy.__mro__[1] is torch.autograd.Function; print('ok')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr

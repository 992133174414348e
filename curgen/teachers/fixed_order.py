"""The DQN teacher's arithmetic in an order no library picks: `TeacherConfig.arithmetic` = "fixed-order".

Why: torch hands the network's matrix products to MKL and its elementwise loops to ATen's kernels, and both
choose their code by the CPU they find (MKL's code path, ATen's CPU capability), rounding the last bit
differently from one CPU type to another. A DQN turns one such bit into another action once two action-values
nearly tie, so torch's teacher runs are byte-identical only on the CPU type that made them
(docs/engineering-notes.md). Here every float operation of an update is written out in numba, and its order
is the code's:

- numba compiles without fast-math (``fastmath=False``, its default): LLVM may neither reassociate a sum nor
  fuse a multiply and an add into an FMA, so each result is a sequence of IEEE-754 operations, each correctly
  rounded, that every x86-64 CPU computes alike. Vector instructions only ever take independent outputs side
  by side (a row of a matrix product, the elements of a tensor), never the terms of one sum, so their width
  cannot change a result. tests/test_fixed_order.py checks it: the same run, bit for bit, compiled for
  x86-64 (SSE2), Haswell (AVX2 and FMA) and this CPU, and under every MKL and ATen setting.
- The only operations besides +, -, * and / are square roots (IEEE requires them correctly rounded; numba's
  ``math.sqrt`` is LLVM's sqrt intrinsic, the CPU's instruction, no libm call) and tanh, written out here
  (`_tanh`) from + - * / alone. No libm function and no vector library is called, so neither glibc's
  ISA-dispatched variants nor torch's SLEEF can enter; powers of Adam's betas are repeated multiplications.
- Matrix products accumulate in float32, each output summing its terms in index order from 0; tanh is
  computed in float64 and rounded once; the gradient norms accumulate in float64 in 16 interleaved partial
  sums added in a fixed order at the end. Everything else is float32, as torch's network is.

The results agree with the torch path (`curgen.teachers.stacked`, `curgen.teachers.dqn`) to a few float32
ulps, not bit for bit: torch sums in other orders, with FMAs. Torch stays the network's definition: its
initialisation (Glorot uniform, `TwoStreamQNetwork`), its parameter tensors, which these kernels read and
update in place through NumPy views, and the reference the tests compare with.

Layout: the stacked parameters of T teachers as `curgen.teachers.stacked.Stack` holds them, weights (T, out,
in) for the online network, (T, in, out) for the target network, biases (T, out); each a tuple of the six
layers in the order of ``TwoStreamQNetwork.parameters()``: task stream, the q stream's three layers, the
head's hidden layer, the output layer.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
"""Every kernel's options. fastmath stays False, numba's default (the module docstring says why);
error_model "numpy" drops Python's division-by-zero check, whose branch keeps LLVM from vectorising a loop
(a division here never has a zero divisor but by a float result, as torch's would)."""

F32 = np.float32
_ZERO, _ONE, _HALF = F32(0.0), F32(1.0), F32(0.5)

# --------------------------------------------------------------------------------------------------------
# tanh from + - * /

_TANH_LIMIT = 10.0
"""|x| beyond which tanh(x) rounds to +-1 in float32 (1 - tanh(10) = 4e-9, below half an ulp of 1, 3e-8)."""
_TANH_TINY = 1e-4
"""|x| below which tanh(x) rounds to x in float32 (tanh(x) = x (1 - x**2/3 + ...), x**2/3 < 2**-25)."""
_HALVINGS = 7
"""expm1(2a) is computed as expm1(2a / 2**7), doubled 7 times: z = 2a / 128 <= 0.16, where the degree-9
Taylor polynomial's relative error is below 2e-14 (z**9 / 10!); each doubling at most doubles a relative
error, so about 2e-12 at the end, against float32's 6e-8 to 1.2e-7 between neighbours: the rounding to float32
is the correct one but in a few cases in 100,000 (none in tests/test_fixed_order.py's 5 million)."""
_E2, _E3, _E4, _E5, _E6, _E7, _E8, _E9 = (1.0 / math.factorial(n) for n in range(2, 10))


@numba.njit(**_JIT)
def _tanh(x):
    """tanh of a float32, in float64 from + - * / alone, rounded to float32 once.

    tanh(a) = e / (e + 2) with e = expm1(2a) for a = |x|: no cancellation at any a, so the relative error stays
    that of e. expm1(z) for z = 2a / 2**_HALVINGS by its Taylor polynomial (Horner), then
    expm1(2u) = expm1(u) (expm1(u) + 2) _HALVINGS times. Branch-free (selects), so LLVM vectorises loops of it."""
    xd = np.float64(x)
    a = min(abs(xd), _TANH_LIMIT)
    z = a * (2.0 / 2.0**_HALVINGS)  # a power of two: exact
    p = _E9
    p = p * z + _E8
    p = p * z + _E7
    p = p * z + _E6
    p = p * z + _E5
    p = p * z + _E4
    p = p * z + _E3
    p = p * z + _E2
    e = (p * z + 1.0) * z
    for _ in range(_HALVINGS):
        e = e * (e + 2.0)
    t = e / (e + 2.0)
    t = t if xd > 0.0 else -t
    return F32(xd if a < _TANH_TINY else t)  # tiny x, signed zeros and subnormals: tanh(x) rounds to x


@numba.njit(**_JIT)
def tanh_(x):
    """tanh in place of every element of x, float32 (n,) contiguous."""
    for i in range(x.shape[0]):
        x[i] = _tanh(x[i])


# --------------------------------------------------------------------------------------------------------
# Matrix products, each sum in index order


@numba.njit(**_JIT)
def _store(acc, c, row, rows):
    """c[row:row + rows] = acc[:rows], elementwise."""
    for r in range(rows):
        for n in range(c.shape[1]):
            c[row + r, n] = acc[r, n]


@numba.njit(**_JIT)
def _product(x, y):
    """x * y elementwise, two float32 (B, n) arrays."""
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        for n in range(x.shape[1]):
            out[i, n] = x[i, n] * y[i, n]
    return out


@numba.njit(**_JIT)
def _matmul(a, m, c):
    """c (I, N) = a (I, K) @ m (K, N), float32: c[i, n] = (..((0 + a[i,0] m[0,n]) + a[i,1] m[1,n]) ..) +
    a[i,K-1] m[K-1,n], every product and sum rounded to float32. Four rows at a time share each row of m; the
    vector loop runs along n, over independent outputs."""
    n_rows, depth = a.shape
    width = m.shape[1]
    acc = np.empty((4, width), dtype=np.float32)
    i = 0
    while i + 4 <= n_rows:
        acc[:] = _ZERO
        for k in range(depth):
            x0, x1, x2, x3 = a[i, k], a[i + 1, k], a[i + 2, k], a[i + 3, k]
            for n in range(width):
                w = m[k, n]
                acc[0, n] += x0 * w
                acc[1, n] += x1 * w
                acc[2, n] += x2 * w
                acc[3, n] += x3 * w
        _store(acc, c, i, 4)
        i += 4
    while i < n_rows:  # the same arithmetic, a row at a time
        acc[0] = _ZERO
        for k in range(depth):
            x0 = a[i, k]
            for n in range(width):
                acc[0, n] += x0 * m[k, n]
        _store(acc, c, i, 1)
        i += 1


@numba.njit(**_JIT)
def _matmul_tn(a, m, c):
    """c (I, N) = a.T @ m for a (K, I), m (K, N), float32, each sum over k in index order (`_matmul`'s
    arithmetic with a read transposed): a weight's gradient from its output's gradient and its input."""
    depth, n_rows = a.shape
    width = m.shape[1]
    acc = np.empty((4, width), dtype=np.float32)
    i = 0
    while i + 4 <= n_rows:
        acc[:] = _ZERO
        for k in range(depth):
            x0, x1, x2, x3 = a[k, i], a[k, i + 1], a[k, i + 2], a[k, i + 3]
            for n in range(width):
                w = m[k, n]
                acc[0, n] += x0 * w
                acc[1, n] += x1 * w
                acc[2, n] += x2 * w
                acc[3, n] += x3 * w
        _store(acc, c, i, 4)
        i += 4
    while i < n_rows:
        acc[0] = _ZERO
        for k in range(depth):
            x0 = a[k, i]
            for n in range(width):
                acc[0, n] += x0 * m[k, n]
        _store(acc, c, i, 1)
        i += 1


@numba.njit(**_JIT)
def _transpose(w, out):
    """out (in, out) = w (out, in).T, a copy; eight rows of w at a time, so that each row of out is written in
    runs of eight (a column at a time is four times slower)."""
    rows, cols = w.shape
    j = 0
    while j + 8 <= rows:
        for k in range(cols):
            for r in range(8):
                out[k, j + r] = w[j + r, k]
        j += 8
    for jj in range(j, rows):
        for k in range(cols):
            out[k, jj] = w[jj, k]


@numba.njit(**_JIT)
def _linear(x, wt, b, out, tanh):
    """out (B, out) = x (B, in) @ wt (in, out) + b (out,), then tanh in place if ``tanh``: the product's sum,
    then the bias added."""
    _matmul(x, wt, out)
    for i in range(out.shape[0]):
        for n in range(out.shape[1]):
            out[i, n] = out[i, n] + b[n]
    if tanh:
        tanh_(out.reshape(-1))


@numba.njit(**_JIT)
def _forward(wt, b, q_in, task_in):
    """Action-values float32 (B, n_actions) of one network, and its activations (task_out, q1, q2, q3, merged,
    hidden), from its transposed weights ``wt`` (six (in, out) arrays) and biases ``b`` (six), on q_in (B, q_dim)
    and task_in (B, task_dim), both C-contiguous."""
    batch, hidden = q_in.shape[0], b[0].shape[0]
    task_out = np.empty((batch, hidden), dtype=np.float32)
    q1 = np.empty((batch, hidden), dtype=np.float32)
    q2 = np.empty((batch, hidden), dtype=np.float32)
    q3 = np.empty((batch, hidden), dtype=np.float32)
    _linear(task_in, wt[0], b[0], task_out, True)
    _linear(q_in, wt[1], b[1], q1, True)
    _linear(q1, wt[2], b[2], q2, True)
    _linear(q2, wt[3], b[3], q3, True)
    merged = _product(q3, task_out)
    hid = np.empty((batch, hidden), dtype=np.float32)
    _linear(merged, wt[4], b[4], hid, True)
    values = np.empty((batch, b[5].shape[0]), dtype=np.float32)
    _linear(hid, wt[5], b[5], values, False)
    return values, (task_out, q1, q2, q3, merged, hid)


@numba.njit(**_JIT)
def _transposed(w):
    """The six weights (out, in) as (in, out) copies, for `_forward`."""
    return (_copy_t(w[0]), _copy_t(w[1]), _copy_t(w[2]), _copy_t(w[3]), _copy_t(w[4]), _copy_t(w[5]))


@numba.njit(**_JIT)
def _copy_t(w):
    out = np.empty((w.shape[1], w.shape[0]), dtype=np.float32)
    _transpose(w, out)
    return out


# --------------------------------------------------------------------------------------------------------
# The update's pieces


@numba.njit(**_JIT)
def _double_q_target(reward, done, q_next_online, q_next_target, next_mask, use_mask, double_q, gamma):
    """`curgen.teachers.dqn.double_q_target` for one teacher's batch: reward + gamma ((1 - done) q_best), float32
    (B,); q_best is the target network's value of the argmax (lowest index on ties) of the online network's
    values (double_q) or its own, over the allowed actions if use_mask (a row allowing none allows all)."""
    batch, n_actions = q_next_target.shape
    out = np.empty(batch, dtype=np.float32)
    for i in range(batch):
        scores = q_next_online[i] if double_q else q_next_target[i]
        any_allowed = False
        if use_mask:
            for a in range(n_actions):
                any_allowed = any_allowed or next_mask[i, a]
        best, best_score = -1, np.float32(-np.inf)
        for a in range(n_actions):
            if use_mask and any_allowed and not next_mask[i, a]:
                continue
            if best < 0 or scores[a] > best_score:
                best, best_score = a, scores[a]
        out[i] = reward[i] + gamma * ((_ONE - done[i]) * q_next_target[i, best])
    return out


@numba.njit(**_JIT)
def _huber(q_taken, target):
    """Mean Huber loss (delta 1) over the batch, float32 (summed in float64 in index order), and its gradient
    with respect to q_taken, float32 (B,): clamp(q_taken - target, -1, 1) / B."""
    batch = q_taken.shape[0]
    scale = F32(1.0) / F32(batch)
    total = 0.0
    grad = np.empty(batch, dtype=np.float32)
    for i in range(batch):
        diff = q_taken[i] - target[i]
        if abs(diff) < _ONE:
            total += np.float64(_HALF * diff * diff)
            grad[i] = scale * diff
        else:
            total += np.float64(abs(diff) - _HALF)
            grad[i] = scale if diff > _ZERO else -scale
    return F32(total / batch), grad


@numba.njit(**_JIT)
def _tanh_backward(grad, y):
    """grad * (1 - y**2) in place of grad: the gradient through tanh from its output y, both (B, n)."""
    for i in range(grad.shape[0]):
        for n in range(grad.shape[1]):
            grad[i, n] = grad[i, n] * (_ONE - y[i, n] * y[i, n])


@numba.njit(**_JIT)
def _layer_grads(grad_out, layer_in):
    """Weight (out, in) and bias (out,) gradients of a linear layer, float32, from its output's gradient
    (B, out) and its input (B, in): sums over the batch in index order."""
    dw = np.empty((grad_out.shape[1], layer_in.shape[1]), dtype=np.float32)
    _matmul_tn(grad_out, layer_in, dw)
    db = np.zeros(grad_out.shape[1], dtype=np.float32)
    for i in range(grad_out.shape[0]):
        for n in range(grad_out.shape[1]):
            db[n] += grad_out[i, n]
    return dw, db


@numba.njit(**_JIT)
def _backward(w, acts, q_in, task_in, grad_q):
    """Gradients ((six weights (out, in)), (six biases)) of a loss whose gradient with respect to the
    action-values is grad_q (B, n_actions), through the network of weights w (six (out, in)) whose forward pass
    left ``acts`` (`_forward`)."""
    task_out, q1, q2, q3, merged, hidden = acts
    dwo, dbo = _layer_grads(grad_q, hidden)
    d_hidden = np.empty_like(hidden)
    _matmul(grad_q, w[5], d_hidden)
    _tanh_backward(d_hidden, hidden)
    dwh, dbh = _layer_grads(d_hidden, merged)
    d_merged = np.empty_like(merged)
    _matmul(d_hidden, w[4], d_merged)
    d_task = _product(d_merged, q3)
    _tanh_backward(d_task, task_out)
    d3 = _product(d_merged, task_out)
    _tanh_backward(d3, q3)
    dw3, db3 = _layer_grads(d3, q2)
    d2 = np.empty_like(q2)
    _matmul(d3, w[3], d2)
    _tanh_backward(d2, q2)
    dw2, db2 = _layer_grads(d2, q1)
    d1 = np.empty_like(q1)
    _matmul(d2, w[2], d1)
    _tanh_backward(d1, q1)
    dw1, db1 = _layer_grads(d1, q_in)
    dwt, dbt = _layer_grads(d_task, task_in)
    return (dwt, dw1, dw2, dw3, dwh, dwo), (dbt, db1, db2, db3, dbh, dbo)


_LANES = 16
"""Partial sums of a gradient's squared norm: element i goes to partial sum i % 16, and the 16 are added in order
at the end; a fixed order that lets the loop run 16 wide without reassociating anything."""


@numba.njit(**_JIT)
def _clip_(g, max_norm):
    """Scale g, float32 (n,), in place to L2 norm at most max_norm: g * (max_norm / max(|g|, max_norm)), as
    `curgen.teachers.dqn.clip_grad_per_tensor`; |g| in float64 (each square exact), rounded to float32."""
    flat = g
    size = flat.shape[0]
    lanes = np.zeros(_LANES)
    body = size - size % _LANES
    for i in range(0, body, _LANES):
        for lane in range(_LANES):
            x = np.float64(flat[i + lane])
            lanes[lane] += x * x
    for i in range(body, size):
        x = np.float64(flat[i])
        lanes[i - body] += x * x
    total = 0.0
    for lane in range(_LANES):
        total += lanes[lane]
    norm = F32(math.sqrt(total))
    scale = max_norm / (norm if norm > max_norm else max_norm)
    for i in range(size):
        flat[i] = flat[i] * scale


@numba.njit(**_JIT)
def _power(base, exponent):
    """base ** exponent, float64, for an integer exponent >= 0, by repeated squaring: no libm pow."""
    result, square = 1.0, base
    while exponent > 0:
        if exponent & 1:
            result = result * square
        square = square * square
        exponent >>= 1
    return result


@numba.njit(**_JIT)
def _adam_(p, g, m, v, step_size, bias2_sqrt, beta1, beta2, eps):
    """One Adam step in place over p, m, v, float32 (n,) as g, with torch's fused CPU kernel's formulas in
    float32: m <- m + (1 - beta1) (g - m); v <- beta2 v + (1 - beta2) g**2;
    p <- p - step_size m / (sqrt(v) / bias2_sqrt + eps). beta1, beta2, eps: float64, rounded to float32 as the
    kernel does, 1 - beta too (taken in float64 first: 1 - float32(0.999) is 1.3e-5 off 0.001, relatively)."""
    b2, one_minus_b1, one_minus_b2, eps32 = F32(beta2), F32(1.0 - beta1), F32(1.0 - beta2), F32(eps)
    for i in range(p.shape[0]):
        grad = g[i]
        mi = m[i] + one_minus_b1 * (grad - m[i])
        vi = b2 * v[i] + one_minus_b2 * (grad * grad)
        m[i] = mi
        v[i] = vi
        p[i] = p[i] - step_size * mi / (np.sqrt(vi) / bias2_sqrt + eps32)


# --------------------------------------------------------------------------------------------------------
# Kernels over T teachers


@numba.njit(**_JIT)
def _learn(online_w, online_b, target_wt, target_b, m_w, m_b, v_w, v_b, q_in, task_in, next_q, next_task, reward,
           done, action, next_mask, use_mask, double_q, gamma, max_norm, lr, step, losses):
    """One gradient step, Adam's ``step``-th, of each of T teachers on its own batch, in place; losses (T,) get
    each mean Huber loss before the step. Teachers are computed one after another, each from its own slices
    alone, so teacher t's bits do not depend on T or on the others."""
    beta1, beta2 = 0.9, 0.999
    step_size = F32(lr / (1.0 - _power(beta1, step)))
    bias2_sqrt = F32(math.sqrt(1.0 - _power(beta2, step)))
    for t in range(q_in.shape[0]):
        w = (online_w[0][t], online_w[1][t], online_w[2][t], online_w[3][t], online_w[4][t], online_w[5][t])
        b = (online_b[0][t], online_b[1][t], online_b[2][t], online_b[3][t], online_b[4][t], online_b[5][t])
        wt = _transposed(w)
        tw = (target_wt[0][t], target_wt[1][t], target_wt[2][t], target_wt[3][t], target_wt[4][t],
              target_wt[5][t])
        tb = (target_b[0][t], target_b[1][t], target_b[2][t], target_b[3][t], target_b[4][t], target_b[5][t])
        q_next_target, _ = _forward(tw, tb, next_q[t], next_task[t])
        q_next_online = q_next_target
        if double_q:
            q_next_online, _ = _forward(wt, b, next_q[t], next_task[t])
        td_target = _double_q_target(reward[t], done[t], q_next_online, q_next_target, next_mask[t], use_mask,
                                     double_q, F32(gamma))
        losses[t] = _regress_(online_w, online_b, m_w, m_b, v_w, v_b, t, wt, q_in[t], task_in[t], action[t],
                              td_target, max_norm, step_size, bias2_sqrt)


@numba.njit(**_JIT)
def _regress_(online_w, online_b, m_w, m_b, v_w, v_b, t, wt, q_in, task_in, action, target, max_norm, step_size,
              bias2_sqrt):
    """Teacher t's Adam step, in place, on the mean Huber loss of Q(s, a) against ``target`` float32 (B,) over
    its batch q_in (B, q_dim), task_in (B, task_dim), action int64 (B,): the forward pass (``wt``: its weights
    transposed, `_transposed`), the loss, the backward pass, per-tensor clipping to ``max_norm``, Adam. Returns the
    loss before the step."""
    beta1, beta2, eps = 0.9, 0.999, 1e-8
    n_actions = online_b[5].shape[1]
    w = (online_w[0][t], online_w[1][t], online_w[2][t], online_w[3][t], online_w[4][t], online_w[5][t])
    b = (online_b[0][t], online_b[1][t], online_b[2][t], online_b[3][t], online_b[4][t], online_b[5][t])
    values, acts = _forward(wt, b, q_in, task_in)
    batch = values.shape[0]
    q_taken = np.empty(batch, dtype=np.float32)
    for i in range(batch):
        q_taken[i] = values[i, action[i]]
    loss, grad_taken = _huber(q_taken, target)
    grad_q = np.zeros((batch, n_actions), dtype=np.float32)
    for i in range(batch):
        grad_q[i, action[i]] += grad_taken[i]
    dw, db = _backward(w, acts, q_in, task_in, grad_q)
    for k in range(6):
        _clip_(dw[k].reshape(-1), F32(max_norm))
        _clip_(db[k], F32(max_norm))
    for k in range(6):
        _adam_(online_w[k][t].reshape(-1), dw[k].reshape(-1), m_w[k][t].reshape(-1), v_w[k][t].reshape(-1),
               step_size, bias2_sqrt, beta1, beta2, eps)
        _adam_(online_b[k][t], db[k], m_b[k][t], v_b[k][t], step_size, bias2_sqrt, beta1, beta2, eps)
    return loss


@numba.njit(**_JIT)
def _learn_mc(online_w, online_b, m_w, m_b, v_w, v_b, q_in, task_in, action, ret, max_norm, lr, step, losses):
    """`_learn` with Monte-Carlo returns ret float32 (T, B) as the regression targets (`curgen.teachers.dqn_mc`):
    no target network and no bootstrap."""
    beta1, beta2 = 0.9, 0.999
    step_size = F32(lr / (1.0 - _power(beta1, step)))
    bias2_sqrt = F32(math.sqrt(1.0 - _power(beta2, step)))
    for t in range(q_in.shape[0]):
        w = (online_w[0][t], online_w[1][t], online_w[2][t], online_w[3][t], online_w[4][t], online_w[5][t])
        losses[t] = _regress_(online_w, online_b, m_w, m_b, v_w, v_b, t, _transposed(w), q_in[t], task_in[t],
                              action[t], ret[t], max_norm, step_size, bias2_sqrt)


@numba.njit(**_JIT)
def _values(online_w, online_b, q_in, task_in, out):
    """out (T, B, n_actions) = each teacher's online network's action-values of its q_in (T, B, q_dim),
    task_in (T, B, task_dim)."""
    for t in range(q_in.shape[0]):
        w = (online_w[0][t], online_w[1][t], online_w[2][t], online_w[3][t], online_w[4][t], online_w[5][t])
        b = (online_b[0][t], online_b[1][t], online_b[2][t], online_b[3][t], online_b[4][t], online_b[5][t])
        values, _ = _forward(_transposed(w), b, q_in[t], task_in[t])
        for i in range(values.shape[0]):
            for n in range(values.shape[1]):
                out[t, i, n] = values[i, n]


# --------------------------------------------------------------------------------------------------------
# Initialisation


def glorot_uniform_(weight: torch.Tensor, generator: torch.Generator | None) -> None:
    """``torch.nn.init.xavier_uniform_(weight, generator=generator)`` (gain 1) in place, bit for bit as torch's
    AVX2 and AVX-512 kernels compute it, on any CPU, and leaving ``generator`` where it leaves it.

    Why: torch draws u = k / 2**24 (k, 24 random bits per element) and computes -a + u (2a) in float32, which
    its AVX2 and AVX-512 builds fuse into one rounding (an FMA) and its default build rounds twice, so the
    initial weights, and with them the whole run, would depend on ATen's CPU capability. Here the same k
    (``torch.randint(0, 2**24)``, the same draws from the generator), and u (2a) - a in float64, where it is exact
    (u and 2a have 24 significant bits each, and the difference is a multiple of a's last bit below 2**47 of it),
    then rounded once to float32: the fused result."""
    fan_out, fan_in = weight.shape
    bound = np.float32(math.sqrt(3.0) * math.sqrt(2.0 / float(fan_in + fan_out)))  # xavier_uniform_'s a
    k = torch.randint(0, 2**24, tuple(weight.shape), generator=generator).numpy()
    u = k.astype(np.float64) * 2.0**-24
    exact = u * (2.0 * np.float64(bound)) - np.float64(bound)
    with torch.no_grad():
        weight.copy_(torch.from_numpy(exact.astype(np.float32)))


# --------------------------------------------------------------------------------------------------------
# Wrappers: torch tensors in, NumPy views to the kernels


def _split(params) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Twelve stacked tensors (weight, bias, ... in the network's order) as (six weights, six biases), NumPy
    views sharing their memory, each C-contiguous."""
    arrays = [p.detach().numpy() for p in params]
    if not all(a.flags.c_contiguous for a in arrays):
        raise ValueError("the fixed-order kernels take C-contiguous parameters")
    return tuple(arrays[0::2]), tuple(arrays[1::2])


def _f32(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32)


def learn(online, target_t, exp_avg, exp_avg_sq, q_feat, task_feat, next_q_feat, next_task_feat, reward, done,
          action, next_mask, step: int, config) -> np.ndarray:
    """`curgen.teachers.stacked.Stack.learn`'s update for T teachers, in place, in the fixed order: online,
    exp_avg, exp_avg_sq are lists of 12 tensors (T, *shape) as ``TwoStreamQNetwork.parameters()``, target_t the
    target network as `curgen.teachers.stacked.forward` takes it (weights (T, in, out)); the batch's arrays have a
    leading T axis (features float32 (T, B, ...), reward and done float32 (T, B), action int64 (T, B), next_mask
    bool (T, B, n_actions) or None). ``step``: Adam's step number, counting this one; config: the
    `curgen.config.TeacherConfig`. Returns the per-teacher losses before the step, float32 (T,)."""
    online_w, online_b = _split(online)
    target_wt, target_b = _split(target_t)
    m_w, m_b = _split(exp_avg)
    v_w, v_b = _split(exp_avg_sq)
    losses = np.empty(len(q_feat), dtype=np.float32)
    use_mask = next_mask is not None
    mask = np.ascontiguousarray(next_mask if use_mask else np.ones((*np.shape(reward), 1), dtype=bool))
    _learn(online_w, online_b, target_wt, target_b, m_w, m_b, v_w, v_b, _f32(q_feat), _f32(task_feat),
           _f32(next_q_feat), _f32(next_task_feat), _f32(reward), _f32(done),
           np.ascontiguousarray(action, dtype=np.int64), mask, use_mask, bool(config.double_q), float(config.gamma),
           float(config.grad_norm_clipping), float(config.lr), int(step), losses)
    return losses


def learn_mc(online, exp_avg, exp_avg_sq, q_feat, task_feat, action, ret, step: int, config) -> np.ndarray:
    """`curgen.teachers.dqn_mc.DQNMCTeacher.learn_step`'s update for T teachers, in place, in the fixed order: Q(s,
    a) regressed on the Monte-Carlo return ``ret`` float32 (T, B) (Huber loss), no target network; the other
    arguments as `learn`'s (config: the `curgen.config.DQNMCConfig`). Returns the losses before the step (T,)."""
    online_w, online_b = _split(online)
    m_w, m_b = _split(exp_avg)
    v_w, v_b = _split(exp_avg_sq)
    losses = np.empty(len(q_feat), dtype=np.float32)
    _learn_mc(online_w, online_b, m_w, m_b, v_w, v_b, _f32(q_feat), _f32(task_feat),
              np.ascontiguousarray(action, dtype=np.int64), _f32(ret), float(config.grad_norm_clipping),
              float(config.lr), int(step), losses)
    return losses


def values(online, q_feat, task_feat) -> np.ndarray:
    """Action-values float32 (T, B, n_actions) of T online networks (12 stacked tensors (T, *shape)) on their
    own q_feat (T, B, q_dim) and task_feat (T, B, task_dim)."""
    online_w, online_b = _split(online)
    q_feat, task_feat = _f32(q_feat), _f32(task_feat)
    out = np.empty((*q_feat.shape[:2], online_b[5].shape[1]), dtype=np.float32)
    _values(online_w, online_b, q_feat, task_feat, out)
    return out

"""The hot path: numba kernels that step compiled networks over time (SPEC §2).

A compiled network is plain arrays (see :mod:`hinton.compiled`): ``inp`` (positions of the input
neurons), ``upd`` (positions of the neurons that compute), ``row`` (CSR offsets, one row per
computing neuron into ``src``/``w``, sources in ascending position), ``bias``, ``decay``.

Timing (normative): at step t the input samples x(t) are written into the input neurons; every
other neuron computes a(t) = κ·a(t−1) + Σ w·o(t−1) + b from the previous outputs of non-input
neurons and the current inputs; all outputs change at once. All state starts at 0. The sum is
taken in that order (decay term, synapses by ascending source position, bias) so that results
are reproducible to the last bit.

A population runs in SIMD lanes, :data:`LANES` networks side by side (:func:`run_population`).
The vectors are LLVM vector types (``<n x double>``) reached through a few ``numba.extending``
intrinsics: :func:`vload`/:func:`vstore`, the arithmetic operators, :func:`_select`, :func:`_fma`.
The transfer function :func:`tanh` is written once, branch-free, and compiles for one float and
for a vector alike, with the same IEEE operations in the same order, so every lane computes
exactly what the single-network kernels compute, and ``tanh.py_func`` (plain Python) too.

Every kernel is ``cache=True``: compiled once per machine, then loaded from disk.
"""

from __future__ import annotations

import math
import operator

import numpy as np
from llvmlite import ir
from numba import prange, types
from numba.core import cgutils
from numba.extending import intrinsic, models, overload, register_model

from ens3.jit import njit

LANES = 16  # networks per block: one value of each is a vector of 16 doubles (two AVX-512 registers)
_PAIR = 2 * LANES  # a vector of two rows of a block
_STAGE = 64  # steps of outputs a block buffers before writing them out network by network

# --- vectors of doubles (LLVM vector types) ------------------------------------------------------


class _Vector(types.Type):
    """``width`` float64 values, one per lane (an LLVM ``<width x double>``)."""

    def __init__(self, width: int) -> None:
        self.width = width
        super().__init__(name=f"f64x{width}")


class _Mask(types.Type):
    """``width`` booleans (an LLVM ``<width x i1>``), as comparing vectors gives."""

    def __init__(self, width: int) -> None:
        self.width = width
        super().__init__(name=f"b1x{width}")


def _ll_vector(width: int, element: ir.Type | None = None) -> ir.VectorType:
    return ir.VectorType(element or ir.DoubleType(), width)


@register_model(_Vector)
class _VectorModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _ll_vector(fe_type.width))


@register_model(_Mask)
class _MaskModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _ll_vector(fe_type.width, ir.IntType(1)))


def _is_number(ty: types.Type) -> bool:
    return isinstance(ty, (types.Float, types.Integer))


def _width(*tys: types.Type) -> int | None:
    """The common width of the vector operands among ``tys`` (numbers go with any), None if none or mixed."""
    widths = {t.width for t in tys if isinstance(t, _Vector)}
    if len(widths) != 1 or not all(isinstance(t, _Vector) or _is_number(t) for t in tys):
        return None
    return widths.pop()


def _to_vector(context, builder, ty, value, width):
    """``value`` of numba type ``ty`` (a vector, or a number to put in every lane) as an LLVM vector."""
    if isinstance(ty, _Vector):
        return value
    scalar = context.cast(builder, value, ty, types.float64)
    one = builder.insert_element(ir.Constant(_ll_vector(width), ir.Undefined), scalar, ir.Constant(ir.IntType(32), 0))
    return _shuffle(builder, one, [0] * width)


def _shuffle(builder, v, lanes):
    return builder.shuffle_vector(v, v, ir.Constant(_ll_vector(len(lanes), ir.IntType(32)), lanes))


def _vector_pointer(context, builder, array_type, array, index, width):
    data = context.make_array(array_type)(context, builder, array).data
    return builder.bitcast(builder.gep(data, [index]), _ll_vector(width).as_pointer())


def _literal_width(width: types.Type) -> int | None:
    if isinstance(width, types.IntegerLiteral) and width.literal_value > 0:
        return width.literal_value
    return None


def _contiguous_doubles(ty: types.Type) -> bool:
    return isinstance(ty, types.Array) and ty.dtype == types.float64 and ty.layout == "C"


@intrinsic(prefer_literal=True)
def vload(typingctx, array, index, width):
    """The ``width`` doubles ``array.flat[index : index + width]`` (a C-contiguous float64 array)."""
    n = _literal_width(width)
    if not (n and _contiguous_doubles(array) and isinstance(index, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        return builder.load(_vector_pointer(context, builder, sig.args[0], args[0], args[1], n), align=8)

    return _Vector(n)(array, index, width), codegen


@intrinsic
def vstore(typingctx, array, index, value):
    """Store a vector into ``array.flat[index : index + width]``."""
    if not (_contiguous_doubles(array) and isinstance(index, types.Integer) and isinstance(value, _Vector)):
        return None

    def codegen(context, builder, sig, args):
        ptr = _vector_pointer(context, builder, sig.args[0], args[0], args[1], sig.args[2].width)
        builder.store(args[2], ptr, align=8)
        return context.get_dummy_value()

    return types.none(array, index, value), codegen


@intrinsic(prefer_literal=True)
def vsplat(typingctx, value, width):
    """A vector of ``width`` lanes, each ``value``."""
    n = _literal_width(width)
    if not (n and _is_number(value)):
        return None

    def codegen(context, builder, sig, args):
        return _to_vector(context, builder, sig.args[0], args[0], n)

    return _Vector(n)(value, width), codegen


@intrinsic
def vtwice(typingctx, v):
    """``v`` followed by itself: twice the lanes."""
    if not isinstance(v, _Vector):
        return None

    def codegen(context, builder, sig, args):
        return _shuffle(builder, args[0], list(range(v.width)) * 2)

    return _Vector(2 * v.width)(v), codegen


@intrinsic(prefer_literal=True)
def vhalf(typingctx, v, which):
    """The first (``which`` = 0) or second (1) half of the lanes of ``v``."""
    if not (isinstance(v, _Vector) and v.width % 2 == 0 and isinstance(which, types.IntegerLiteral)):
        return None
    half = v.width // 2
    first = half * which.literal_value

    def codegen(context, builder, sig, args):
        return _shuffle(builder, args[0], list(range(first, first + half)))

    return _Vector(half)(v, which), codegen


@intrinsic(prefer_literal=True)
def vmask(typingctx, bits, index, width):
    """``width`` lanes, lane l set where bit l of the integer ``bits[index]`` is."""
    n = _literal_width(width)
    integers = isinstance(bits, types.Array) and isinstance(bits.dtype, types.Integer)
    if not (n and integers and isinstance(index, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        data = context.make_array(sig.args[0])(context, builder, args[0]).data
        word = builder.load(builder.gep(data, [args[1]]))
        if word.type.width > n:
            word = builder.trunc(word, ir.IntType(n))
        elif word.type.width < n:
            word = builder.zext(word, ir.IntType(n))
        return builder.bitcast(word, _ll_vector(n, ir.IntType(1)))

    return _Mask(n)(bits, index, width), codegen


def _elementwise(build, result_type):
    @intrinsic
    def op(typingctx, a, b):
        n = _width(a, b)
        if n is None:
            return None

        def codegen(context, builder, sig, args):
            x = _to_vector(context, builder, sig.args[0], args[0], n)
            y = _to_vector(context, builder, sig.args[1], args[1], n)
            return build(builder, x, y)

        return result_type(n)(a, b), codegen

    @overload(build.operator)
    def _ol(a, b):
        if _width(a, b) is not None:
            return lambda a, b: op(a, b)


def _build(op, method, *extra):
    def build(builder, x, y):
        return getattr(builder, method)(*extra, x, y)

    build.operator = op
    return build


for _op, _method, _extra, _result in (
    (operator.add, "fadd", (), _Vector),
    (operator.sub, "fsub", (), _Vector),
    (operator.mul, "fmul", (), _Vector),
    (operator.truediv, "fdiv", (), _Vector),
    (operator.lt, "fcmp_ordered", ("<",), _Mask),
    (operator.gt, "fcmp_ordered", (">",), _Mask),
):
    _elementwise(_build(_op, _method, *_extra), _result)


@intrinsic
def _vabs(typingctx, a):
    if not isinstance(a, _Vector):
        return None

    def codegen(context, builder, sig, args):
        ty = _ll_vector(a.width)
        fabs = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ty, [ty]), f"llvm.fabs.v{a.width}f64")
        return builder.call(fabs, [args[0]])

    return a(a), codegen


@overload(abs)
def _abs_vector(a):
    if isinstance(a, _Vector):
        return lambda a: _vabs(a)


@intrinsic
def _select_impl(typingctx, condition, a, b):
    if isinstance(condition, _Mask) and all(
        (isinstance(t, _Vector) and t.width == condition.width) or _is_number(t) for t in (a, b)
    ):
        n = condition.width

        def codegen(context, builder, sig, args):
            x = _to_vector(context, builder, sig.args[1], args[1], n)
            y = _to_vector(context, builder, sig.args[2], args[2], n)
            return builder.select(args[0], x, y)

        return _Vector(n)(condition, a, b), codegen
    if isinstance(condition, types.Boolean) and _is_number(a) and _is_number(b):

        def codegen(context, builder, sig, args):
            x = context.cast(builder, args[1], sig.args[1], types.float64)
            y = context.cast(builder, args[2], sig.args[2], types.float64)
            return builder.select(args[0], x, y)

        return types.float64(condition, a, b), codegen
    return None


# The functions below are plain Python (what ``tanh.py_func`` runs) with numba overloads that
# compile them for floats and vectors.


def _select(condition, a, b):
    """``a if condition else b``, lane by lane for vectors; both sides are always evaluated."""
    return a if condition else b


@overload(_select)
def _select_ol(condition, a, b):
    return lambda condition, a, b: _select_impl(condition, a, b)


def _fma(a, b, c):
    """a·b + c with one rounding (IEEE fusedMultiplyAdd), in exact integer arithmetic."""
    a, b, c = float(a), float(b), float(c)
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return a * b + c
    (na, da), (nb, db), (nc, dc) = a.as_integer_ratio(), b.as_integer_ratio(), c.as_integer_ratio()
    d = max(da * db, dc)  # powers of two
    exact = na * nb * (d // (da * db)) + nc * (d // dc)
    if exact == 0:
        return a * b + c  # the sign of an exact zero, as IEEE gives it
    try:
        return exact / d  # int / int rounds correctly
    except OverflowError:
        return math.inf if exact > 0 else -math.inf


@intrinsic
def _fma_impl(typingctx, a, b, c):
    n = _width(a, b, c)
    if n is None and not all(_is_number(t) for t in (a, b, c)):
        return None
    ty = ir.DoubleType() if n is None else _ll_vector(n)
    name = "llvm.fma.f64" if n is None else f"llvm.fma.v{n}f64"

    def codegen(context, builder, sig, args):
        if n is None:
            values = [context.cast(builder, v, t, types.float64) for v, t in zip(args, sig.args)]
        else:
            values = [_to_vector(context, builder, t, v, n) for v, t in zip(args, sig.args)]
        fma = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ty, [ty] * 3), name)
        return builder.call(fma, values)

    return (types.float64 if n is None else _Vector(n))(a, b, c), codegen


@overload(_fma)
def _fma_ol(a, b, c):
    return lambda a, b, c: _fma_impl(a, b, c)


# 1.5·2^52 + 1023: adding it to a number below 2^51 rounds that to an integer n and leaves n + 1023 in
# the low bits of the sum, whence 2^n by shifting them into the exponent field
_MAGIC = 6755399441055744.0 + 1023.0


def _pow2(t):
    """2^n for t = n + _MAGIC (n a small integer, as the sum above leaves it)."""
    return math.ldexp(1.0, int(t - _MAGIC))


@intrinsic
def _pow2_bits(typingctx, t):
    if isinstance(t, types.Float):
        float_type, int_type, sig = ir.DoubleType(), ir.IntType(64), types.float64(t)
    elif isinstance(t, _Vector):
        float_type, int_type, sig = _ll_vector(t.width), _ll_vector(t.width, ir.IntType(64)), t(t)
    else:
        return None

    def codegen(context, builder, signature, args):
        shift = ir.Constant(int_type, 52 if isinstance(t, types.Float) else [52] * t.width)
        # the low bits of t hold n + 1023: shifted into the exponent field they make 2^n
        return builder.bitcast(builder.shl(builder.bitcast(args[0], int_type), shift), float_type)

    return sig, codegen


@overload(_pow2)
def _pow2_ol(t):
    return lambda t: _pow2_bits(t)


# --- the transfer function ------------------------------------------------------------------------

# |x| <= 0.625: Cephes' rational approximation x + x·s·P(s)/Q(s), s = x² (relative error < 3e-16).
_P0, _P1, _P2 = -9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3
_Q0, _Q1, _Q2 = 1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3
# above: tanh z = 1 − 2/(1 + e^{2z}), e^{2z} = 2^n·e^r with r = 2z − n·ln 2 (Cody–Waite, two parts of
# ln 2) and e^r = (Q(r²) + r·P(r²)) / (Q(r²) − r·P(r²)), Cephes' Padé form of exp.
_EP0, _EP1, _EP2 = 1.26177193074810590878e-4, 3.02994407707441961300e-2, 9.99999999999999999910e-1
_EQ0, _EQ1, _EQ2, _EQ3 = 3.00198505138664455042e-6, 2.52448340349684104192e-3, 2.27265548208155028766e-1, 2.0
_LN2_HI, _LN2_LO = 6.93145751953125e-1, 1.42860682030941723212e-6
_2_OVER_LN2 = 2.0 / math.log(2.0)
_Z_MAX = 20.0  # tanh is 1.0 in double precision from 19.06 on; the clamp keeps 2^n in range


@njit(cache=True, inline="always", error_model="numpy")
def tanh(x):  # pragma: no cover - compiled
    """tanh(x) to within 2 ulp of libm's: the transfer function of every neuron, of a float or a vector.

    Branch-free: both forms are computed and one selected, with a single division, so it runs in
    SIMD lanes. ``tanh.py_func`` is the same arithmetic in Python, operation for operation.
    """
    z = abs(x)
    zc = _select(z < _Z_MAX, z, _Z_MAX)
    t = _fma(zc, _2_OVER_LN2, _MAGIC)
    n = t - _MAGIC
    r = _fma(n, -_LN2_LO, _fma(n, -_LN2_HI, zc * 2.0))
    rr = r * r
    pr = r * _fma(_fma(_EP0, rr, _EP1), rr, _EP2)
    qr = _fma(_fma(_fma(_EQ0, rr, _EQ1), rr, _EQ2), rr, _EQ3)
    d = qr - pr  # e^{2z} = 2^n (qr + pr) / d
    s = x * x
    big = z > 0.625
    num = _select(big, d + d, x * s * _fma(_fma(_P0, s, _P1), s, _P2))
    den = _select(big, _fma(_pow2(t), qr + pr, d), _fma(_fma(s + _Q0, s, _Q1), s, _Q2))
    q = num / den
    return _select(big, _select(x > 0.0, 1.0 - q, q - 1.0), x + q)


# --- one network ----------------------------------------------------------------------------------


@njit(cache=True, inline="always", error_model="numpy")
def _step(x, t, inp, upd, row, src, w, bias, decay, o, act, new):  # pragma: no cover - compiled
    """Advance the state (o, act) of one network by one step with input row ``x[t]``."""
    for j in range(inp.shape[0]):
        o[inp[j]] = x[t, j]
    for r in range(upd.shape[0]):
        i = upd[r]
        a = decay[i] * act[i]
        for s in range(row[r], row[r + 1]):
            a += w[s] * o[src[s]]
        a += bias[i]
        act[i] = a
        new[r] = tanh(a)
    for r in range(upd.shape[0]):
        o[upd[r]] = new[r]


@njit(cache=True, error_model="numpy")
def _run(x, inp, upd, row, src, w, bias, decay, rec, out):  # pragma: no cover - compiled
    """Run one network from rest over all of ``x``; ``out[t, c]`` = output of neuron ``rec[c]``."""
    n = bias.shape[0]
    o = np.zeros(n)
    act = np.zeros(n)
    new = np.zeros(upd.shape[0])
    for t in range(x.shape[0]):
        _step(x, t, inp, upd, row, src, w, bias, decay, o, act, new)
        for c in range(rec.shape[0]):
            out[t, c] = o[rec[c]]


@njit(cache=True, error_model="numpy")
def run_traces(x, inp, upd, row, src, w, bias, decay):  # pragma: no cover - compiled
    """Every neuron's output at every step: (T, n_neurons)."""
    n = bias.shape[0]
    out = np.empty((x.shape[0], n))
    _run(x, inp, upd, row, src, w, bias, decay, np.arange(n), out)
    return out


@njit(cache=True, error_model="numpy")
def step_state(x, inp, upd, row, src, w, bias, decay, o, act, new):  # pragma: no cover - compiled
    """One step of one network in place, for simulators driven step by step (x has one row)."""
    _step(x, 0, inp, upd, row, src, w, bias, decay, o, act, new)


@njit(cache=True, error_model="numpy")
def run_state(x, inp, upd, row, src, w, bias, decay, o, act, new, rec, out):  # pragma: no cover - compiled
    """Continue one network from the state (o, act) over all rows of ``x``; ``out[t, c]`` = output of ``rec[c]``."""
    for t in range(x.shape[0]):
        _step(x, t, inp, upd, row, src, w, bias, decay, o, act, new)
        for c in range(rec.shape[0]):
            out[t, c] = o[rec[c]]


# --- a population, LANES networks at a time -------------------------------------------------------


@intrinsic
def _address(typingctx, array):
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, sig, args):
        return builder.ptrtoint(context.make_array(sig.args[0])(context, builder, args[0]).data, ir.IntType(64))

    return types.int64(array), codegen


@njit(cache=True, error_model="numpy")
def _zeros64(n):  # pragma: no cover - compiled
    """n zeros starting on a 64-byte boundary (vector loads and stores then never split a cache line)."""
    buffer = np.zeros(n + 8)
    start = ((-_address(buffer)) % 64) // 8
    return buffer[start : start + n]


@njit(cache=True, parallel=True, error_model="numpy")
def run_population(
    x,
    out,
    targets,
    error,
    alone,
    group_ptr,
    group_rows,
    group_slot,
    entry_ptr,
    entry_src,
    entry_lanes,
    w,
    bias,
    decay,
    in_ptr,
    in_slot,
    in_col,
    lane_in_ptr,
    lane_in_slot,
    lane_in_lane,
    lane_in_col,
    out_slot,
    out_same,
    lane_net,
    n_slots,
):  # pragma: no cover - compiled
    """Run a packed population over the inputs ``x``: fill ``out`` (n_networks, T, n_outputs) with its
    outputs or, when ``targets`` (T, n_outputs) has rows, ``error`` (n_networks,) with each network's
    mean squared error (1/T) Σ_t Σ_i (target_i(t) − output_i(t))² instead (``out`` is then not used).

    The error is summed as the outputs are computed, step by step, one running sum per network in
    float64, t then i, exactly as a sum over the stored outputs would be; no (P, T, m) array is
    written, so evaluation for evolution streams nothing but the inputs and targets through memory.

    Blocks of LANES networks run in parallel, one block per task (:func:`_run_block`); with
    ``alone``, networks do, one per task, in plain floats (:func:`_run_alone`): for populations too
    small to fill blocks, where the empty lanes would cost more than the vectors save. Both give the
    same bits. (The caller allocates ``out`` with NumPy, which backs large arrays with huge pages: a
    fresh array's first writes fault in much faster than with numba's allocation.)
    """
    if alone:
        for p in prange(error.shape[0] if targets.shape[0] else out.shape[0]):
            _run_alone(
                p // LANES,
                p % LANES,
                x,
                group_ptr,
                group_rows,
                group_slot,
                entry_ptr,
                entry_src,
                entry_lanes,
                w,
                bias,
                decay,
                in_ptr,
                in_slot,
                in_col,
                lane_in_ptr,
                lane_in_slot,
                lane_in_lane,
                lane_in_col,
                out_slot,
                n_slots,
                p,
                out,
                targets,
                error,
            )
    else:
        for b in prange(group_ptr.shape[0] - 1):
            _run_block(
                b,
                x,
                group_ptr,
                group_rows,
                group_slot,
                entry_ptr,
                entry_src,
                entry_lanes,
                w,
                bias,
                decay,
                in_ptr,
                in_slot,
                in_col,
                lane_in_ptr,
                lane_in_slot,
                lane_in_lane,
                lane_in_col,
                out_slot,
                out_same,
                lane_net,
                n_slots,
                out,
                targets,
                error,
            )


@njit(cache=True, error_model="numpy")
def _run_block(
    b,
    x,
    group_ptr,
    group_rows,
    group_slot,
    entry_ptr,
    entry_src,
    entry_lanes,
    w,
    bias,
    decay,
    in_ptr,
    in_slot,
    in_col,
    lane_in_ptr,
    lane_in_slot,
    lane_in_lane,
    lane_in_col,
    out_slot,
    out_same,
    lane_net,
    n_slots,
    out,
    targets,
    error,
):  # pragma: no cover - compiled
    """Step block ``b``'s LANES networks together over all of ``x``, one network per lane; their outputs
    go to ``out``, or their mean squared errors against ``targets`` to ``error`` (see :func:`run_population`).

    State: ``o[parity, slot, lane]`` (outputs, double-buffered: read the previous step, write the
    next) and ``act[row, lane]``. A row is a slot that computes in some lane of the block; rows go
    two by two (a group: one vector of 2·LANES values, so the two rows' arithmetic interleaves),
    an odd last row alone. A group's entries are the union of its lanes' synapses into its rows,
    by ascending source slot; a lane adds an entry's term to a row only if it has that synapse
    (its bit in ``entry_lanes``), so every lane performs exactly its own network's additions, in
    its own order. Lanes where a row's slot does not compute have zero bias and decay; their
    values are never read (absent neuron) or are overwritten at the next step (an input there).
    """
    T = x.shape[0]
    n_out = out_slot.shape[1]
    g0, g1 = group_ptr[b], group_ptr[b + 1]
    half = n_slots * LANES
    o = _zeros64(2 * half)
    act = _zeros64((g1 - g0) * _PAIR)
    stage = _zeros64(n_out * _STAGE * LANES)  # outputs of the last steps, [output, step, lane]
    first = b * LANES
    score = targets.shape[0] > 0
    squares = vsplat(0.0, LANES)  # per lane: Σ (target − output)² so far
    lane_squares = _zeros64(LANES)  # the same, for blocks whose lanes have different output slots
    for t in range(T):
        cur = (t & 1) * half
        nxt = half - cur
        for j in range(in_ptr[b], in_ptr[b + 1]):  # an input slot in every lane that has it
            vstore(o, cur + in_slot[j] * LANES, vsplat(x[t, in_col[j]], LANES))
        for j in range(lane_in_ptr[b], lane_in_ptr[b + 1]):  # an input slot of some lanes only
            o[cur + lane_in_slot[j] * LANES + lane_in_lane[j]] = x[t, lane_in_col[j]]
        for g in range(g0, g1):
            k = (g - g0) * _PAIR
            if group_rows[g] == 2:
                a = vload(decay, g * _PAIR, _PAIR) * vload(act, k, _PAIR)
                for e in range(entry_ptr[g], entry_ptr[g + 1]):
                    term = vload(w, e * _PAIR, _PAIR) * vtwice(vload(o, cur + entry_src[e] * LANES, LANES))
                    a = _select(vmask(entry_lanes, e, _PAIR), a + term, a)
                a = a + vload(bias, g * _PAIR, _PAIR)
                vstore(act, k, a)
                y = tanh(a)
                vstore(o, nxt + group_slot[g, 0] * LANES, vhalf(y, 0))
                vstore(o, nxt + group_slot[g, 1] * LANES, vhalf(y, 1))
            else:
                a1 = vload(decay, g * _PAIR, LANES) * vload(act, k, LANES)
                for e in range(entry_ptr[g], entry_ptr[g + 1]):
                    term1 = vload(w, e * _PAIR, LANES) * vload(o, cur + entry_src[e] * LANES, LANES)
                    a1 = _select(vmask(entry_lanes, e, LANES), a1 + term1, a1)
                a1 = a1 + vload(bias, g * _PAIR, LANES)
                vstore(act, k, a1)
                vstore(o, nxt + group_slot[g, 0] * LANES, tanh(a1))
        if score:
            if out_same[b]:
                for c in range(n_out):
                    d = vsplat(targets[t, c], LANES) - vload(o, nxt + out_slot[first, c] * LANES, LANES)
                    squares = squares + d * d
            else:
                for lane in range(LANES):
                    for c in range(n_out):
                        d = targets[t, c] - o[nxt + out_slot[first + lane, c] * LANES + lane]
                        lane_squares[lane] += d * d
            continue
        i = t % _STAGE
        if out_same[b]:
            for c in range(n_out):
                vstore(stage, (c * _STAGE + i) * LANES, vload(o, nxt + out_slot[first, c] * LANES, LANES))
        else:
            for lane in range(LANES):
                for c in range(n_out):
                    stage[(c * _STAGE + i) * LANES + lane] = o[nxt + out_slot[first + lane, c] * LANES + lane]
        if i == _STAGE - 1 or t == T - 1:
            t0 = t - i
            for lane in range(LANES):
                p = lane_net[first + lane]
                if p >= 0:
                    for c in range(n_out):
                        for step in range(i + 1):
                            out[p, t0 + step, c] = stage[(c * _STAGE + step) * LANES + lane]
    if score:
        if out_same[b]:
            vstore(lane_squares, 0, squares)
        for lane in range(LANES):
            p = lane_net[first + lane]
            if p >= 0:
                error[p] = lane_squares[lane] / T


@njit(cache=True, error_model="numpy")
def _run_alone(
    b,
    lane,
    x,
    group_ptr,
    group_rows,
    group_slot,
    entry_ptr,
    entry_src,
    entry_lanes,
    w,
    bias,
    decay,
    in_ptr,
    in_slot,
    in_col,
    lane_in_ptr,
    lane_in_slot,
    lane_in_lane,
    lane_in_col,
    out_slot,
    n_slots,
    p,
    out,
    targets,
    error,
):  # pragma: no cover - compiled
    """Step the network in lane ``lane`` of block ``b`` alone over all of ``x``: its outputs go to ``out[p]``,
    or its mean squared error against ``targets`` to ``error[p]`` (see :func:`run_population`).

    It walks its block's rows and entries, skipping those its lane does not have, so it performs
    the same operations in the same order as in its lane.
    """
    T = x.shape[0]
    n_out = out_slot.shape[1]
    g0, g1 = group_ptr[b], group_ptr[b + 1]
    o = np.zeros((2, n_slots))
    act = np.zeros((g1 - g0, 2))
    score = targets.shape[0] > 0
    squares = 0.0
    for t in range(T):
        cur = t & 1
        nxt = 1 - cur
        for j in range(in_ptr[b], in_ptr[b + 1]):
            o[cur, in_slot[j]] = x[t, in_col[j]]
        for j in range(lane_in_ptr[b], lane_in_ptr[b + 1]):
            if lane_in_lane[j] == lane:
                o[cur, lane_in_slot[j]] = x[t, lane_in_col[j]]
        for g in range(g0, g1):
            for h in range(group_rows[g]):
                a = decay[g, h, lane] * act[g - g0, h]
                bit = np.int64(1) << (h * LANES + lane)
                for e in range(entry_ptr[g], entry_ptr[g + 1]):
                    if entry_lanes[e] & bit:
                        a += w[e, h, lane] * o[cur, entry_src[e]]
                a += bias[g, h, lane]
                act[g - g0, h] = a
                o[nxt, group_slot[g, h]] = tanh(a)
        for c in range(n_out):
            if score:
                d = targets[t, c] - o[nxt, out_slot[b * LANES + lane, c]]
                squares += d * d
            else:
                out[p, t, c] = o[nxt, out_slot[b * LANES + lane, c]]
    if score:
        error[p] = squares / T

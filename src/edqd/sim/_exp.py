"""``exp`` for the controllers' tanh, compiled inline: the same bits as the C library's, without the call.

Why: the perceptron's two ``tanh`` cost two calls of libm's ``exp`` per robot-step, and a call from Numba's
code goes through glibc's wrapper (which checks for errno) to the selected variant, with the caller's vector
registers saved around it. Written inline, both ``exp`` of a robot-step are a few fused multiply-adds each that
the processor runs side by side.

Same bits: this is the algorithm of ARM's optimized-routines ``exp`` (MIT licence), which glibc has shipped
since 2.28, step for step as glibc's FMA variant (``__exp_fma``, the one picked on any x86-64 with FMA and
AVX2) computes it: ``y = k ln2/128 + r`` with ``k`` the nearest integer, ``exp(y) = 2^(k/128) exp(r)``, a table of
``2^(j/128)`` as a double and its relative error, and a degree-5 polynomial for ``exp(r) - 1``. The table is
computed here (``_tables``); the constants are glibc's. ``tests/sim/test_exp.py`` checks it against
``math.exp`` (which calls libm) bit for bit. So runs keep their bytes, and no longer depend on which ``exp``
the machine's C library has (they still do on its ``sin`` and ``cos``).

Domain: ``y`` is clamped to [-40, 40], where it needs no special cases (no overflow, no subnormal, the table's
power of two stays in range). That is all ``tanh`` needs: for ``|y| >= 40`` its ``1 - 2 / (exp(y) + 1)`` is
exactly +-1 whatever the ``exp`` (``_controller._tanh`` says so itself).
"""

from __future__ import annotations

from decimal import Decimal, localcontext

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

CLAMP = 40.0  # |y| beyond this is clamped (see the module's docstring)

INV_LN2_N = float.fromhex("0x1.71547652b82fep+7")  # 128 / ln 2
NEG_LN2_HI_N = float.fromhex("-0x1.62e42fefa0000p-8")  # -ln 2 / 128 in two parts: the high one has
NEG_LN2_LO_N = float.fromhex("-0x1.cf79abc9e3b3ap-47")  # trailing zeros, so k * hi is exact
SHIFT = float.fromhex("0x1.8p52")  # adding it rounds to an integer
C2 = float.fromhex("0x1.ffffffffffdbdp-2")  # exp(r) - 1 ~ r + C2 r^2 + ... + C5 r^5 on |r| <= ln 2 / 256
C3 = float.fromhex("0x1.555555555543cp-3")
C4 = float.fromhex("0x1.55555cf172b91p-5")
C5 = float.fromhex("0x1.1111167a4d017p-7")
TABLE_BITS = 7
N_TABLE = 1 << TABLE_BITS  # 128
POW2_BIAS = 64  # POW2[q + POW2_BIAS] = 2^q for |q| <= 64; |y| <= 40 needs |q| <= 58


def _tables() -> tuple[np.ndarray, np.ndarray]:
    """``2^(j/128)`` rounded to a double, and the rounding's relative error rounded to a double, j = 0..127."""
    with localcontext() as ctx:
        ctx.prec = 60
        ln2 = Decimal(2).ln()
        head = np.empty(N_TABLE)
        tail = np.empty(N_TABLE)
        for j in range(N_TABLE):
            exact = (ln2 * j / N_TABLE).exp()
            head[j] = float(exact)  # Decimal to float rounds to nearest
            tail[j] = float((exact - Decimal(head[j])) / Decimal(head[j]))
    return head, tail


EXP_HEAD, EXP_TAIL = _tables()
POW2 = np.array([2.0**q for q in range(-POW2_BIAS, POW2_BIAS + 1)])


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` with one rounding (LLVM's ``llvm.fma``: one instruction where the processor has FMA)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return sig, codegen


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def exp_clamped(y):
    """``exp(min(max(y, -40), 40))``, bit for bit glibc's ``exp`` there (see the module's docstring)."""
    yc = min(max(y, -CLAMP), CLAMP)
    kd = fma(yc, INV_LN2_N, SHIFT) - SHIFT  # k, the nearest integer to y * 128 / ln 2, as a double
    r = fma(kd, NEG_LN2_HI_N, yc)
    r = fma(kd, NEG_LN2_LO_N, r)  # y - k ln 2 / 128, |r| <= ln 2 / 256
    k = np.int64(kd)
    j = k & (N_TABLE - 1)
    q = min(max((k >> TABLE_BITS) + POW2_BIAS, 0), 2 * POW2_BIAS)  # 2^(k // 128); the bounds only guard a NaN
    scale = EXP_HEAD[j] * POW2[q]  # exact: a power of two
    # tmp = tail + r + r^2 (C2 + r C3) + r^4 (C4 + r C5), in glibc's order of operations
    p23 = fma(r, C3, C2)
    t = r + EXP_TAIL[j]
    r2 = r * r
    p45 = fma(r, C5, C4)
    tmp = fma(p23, r2, t)
    tmp = fma(r2 * r2, p45, tmp)
    return fma(scale, tmp, scale)

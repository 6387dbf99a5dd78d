"""The array namespace the env's terms are written against, so that one function serves the
NumPy arrays of the C MuJoCo backend and torch tensors (CPU or CUDA: a GPU physics backend's
state, hmimic.sim.backend_warp) without a second copy of any term.

The names are the Python array API standard's (`xp.concat`, `xp.linalg.vector_norm`,
`xp.astype`, `xp.remainder`, ... : https://data-apis.org/array-api/); NumPy >= 2 is itself a
standard namespace, so `array_namespace` of NumPy arrays is `numpy` and the NumPy path computes
exactly what it computed before (the kept policies' goldens hold it). torch spells a few names
differently (`dim` for `axis` in some, tensors only in `maximum`); `TorchNamespace` adapts those
and forwards the rest. torch is imported only when a tensor is seen.

    xp = array_namespace(cmd_xy, vel_xy)
    return beta * xp.exp(-xp.sum((cmd_xy - vel_xy) ** 2, axis=-1) / lam)
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np


def is_tensor(a: Any) -> bool:
    """Whether `a` is a torch tensor (without importing torch where nobody has)."""
    torch = sys.modules.get("torch")
    return torch is not None and isinstance(a, torch.Tensor)


def array_namespace(*arrays: Any) -> Any:
    """`numpy`, or the torch adapter where any argument is a tensor (scalars and None are
    ignored; NumPy arrays mixed with tensors are the caller's error, as in the standard)."""
    for a in arrays:
        if is_tensor(a):
            return TORCH
    return np


class _TorchLinalg:
    @staticmethod
    def vector_norm(x: Any, axis: int | None = None, keepdims: bool = False) -> Any:
        import torch
        return torch.linalg.vector_norm(x, dim=axis, keepdim=keepdims)


class TorchNamespace:
    """The standard's names, on torch; anything not adapted here is torch's own."""

    linalg = _TorchLinalg()

    def __getattr__(self, name: str) -> Any:
        import torch
        return getattr(torch, name)

    @staticmethod
    def _pair(x1: Any, x2: Any) -> tuple[Any, Any]:
        import torch
        ref = x1 if isinstance(x1, torch.Tensor) else x2
        return (torch.as_tensor(x1, dtype=ref.dtype, device=ref.device),
                torch.as_tensor(x2, dtype=ref.dtype, device=ref.device))

    def maximum(self, x1: Any, x2: Any) -> Any:
        import torch
        return torch.maximum(*self._pair(x1, x2))

    def minimum(self, x1: Any, x2: Any) -> Any:
        import torch
        return torch.minimum(*self._pair(x1, x2))

    @staticmethod
    def sum(x: Any, axis: int | None = None, dtype: Any = None) -> Any:
        import torch
        return torch.sum(x, dim=axis, dtype=dtype) if axis is not None else \
            torch.sum(x, dtype=dtype)

    @staticmethod
    def max(x: Any, axis: int | None = None) -> Any:
        import torch
        return torch.amax(x, dim=axis) if axis is not None else torch.max(x)

    @staticmethod
    def all(x: Any, axis: int | None = None) -> Any:
        import torch
        return torch.all(x, dim=axis) if axis is not None else torch.all(x)

    @staticmethod
    def concat(arrays: Any, axis: int = 0) -> Any:
        import torch
        return torch.cat(tuple(arrays), dim=axis)

    @staticmethod
    def stack(arrays: Any, axis: int = 0) -> Any:
        import torch
        return torch.stack(tuple(arrays), dim=axis)

    @staticmethod
    def astype(x: Any, dtype: Any) -> Any:
        return x.to(dtype)



TORCH = TorchNamespace()


def zeros(n: int, like: Any) -> Any:
    """(n,) float64 zeros in the namespace and on the device of `like`."""
    if is_tensor(like):
        import torch
        return torch.zeros(n, dtype=torch.float64, device=like.device)
    return np.zeros(n)

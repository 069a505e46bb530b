"""The torch device and threads of a worker process (``compute.device``, ``compute.flush_denormal``)."""

from __future__ import annotations


def resolve_device(compute) -> str:
    """``compute.device`` as a torch device name: ``auto`` is CUDA when torch sees a GPU (UserError for a
    ``cuda`` that is not there)."""
    import torch

    from gim.errors import UserError

    want = getattr(compute.device, "value", compute.device) if compute is not None else "cpu"
    if want == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if want == "cuda" and not torch.cuda.is_available():
        raise UserError("compute.device=cuda but torch sees no GPU (a CPU build of torch?); use compute.device=cpu")
    return str(want)


def configure_torch(compute=None) -> str:
    """One torch thread per worker process, subnormals flushed (``compute.flush_denormal``); returns the device."""
    import torch

    torch.set_num_threads(1)
    if compute is None or bool(compute.flush_denormal):
        torch.set_flush_denormal(True)
    return resolve_device(compute)

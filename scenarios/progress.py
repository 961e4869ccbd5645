"""Progress bars on stderr for the long runs (simulate, train, evaluate).

tqdm is imported only when a bar is shown, so commands that run quietly (``--json``, tests)
and ``bahis --help`` do not pay for the import (benchmarks/bench_cli.py).
"""

from __future__ import annotations

import sys
from typing import Any


class _NoBar:
    """What a disabled bar is: every call does nothing."""

    def update(self, n: int = 1) -> None:
        pass

    def set_postfix(self, **kwargs: Any) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, desc: str, enabled: bool, delay: float = 0.0) -> Any:
    """A tqdm bar of ``total`` dialogues on stderr, or a silent stand-in when not ``enabled``;
    ``delay``: seconds before it appears (short runs show none)."""
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="dlg", file=sys.stderr, leave=False,
                dynamic_ncols=True, delay=delay)


__all__ = ["progress_bar"]

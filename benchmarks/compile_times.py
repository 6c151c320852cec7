"""CPU seconds numba spends compiling each kernel during one ``vastpath`` command.

    NUMBA_CACHE_DIR=$(mktemp -d) PYTHONPATH=src .venv/bin/python benchmarks/compile_times.py \
        plan --no-figures --out out

Wraps ``Dispatcher.compile`` (numba's entry for one signature, whether it compiles or loads
from the cache) with a process-CPU timer, subtracts nested compiles from their callers, runs
the command in this process and prints, to stderr, the process's CPU, the sum of the compile
times and the top dispatchers with how many signatures each compiled. An empty cache folder
gives a first run's compile; a warm one shows what loading the cache costs.
"""

from __future__ import annotations

import sys
import time
from collections import Counter, defaultdict

from numba.core.dispatcher import Dispatcher

_compile = Dispatcher.compile
_stack: list[float] = []
own: Counter[str] = Counter()
signatures: defaultdict[str, set[str]] = defaultdict(set)


def _timed(self: Dispatcher, sig: object) -> object:
    t0 = time.process_time()
    _stack.append(0.0)
    try:
        return _compile(self, sig)
    finally:
        spent = time.process_time() - t0
        nested = _stack.pop()
        name = f"{self.py_func.__module__}.{self.py_func.__qualname__}"
        own[name] += spent - nested
        signatures[name].add(str(sig))
        if _stack:
            _stack[-1] += spent


def main() -> None:
    Dispatcher.compile = _timed
    t0 = time.process_time()
    from vastpath.cli import main as cli

    sys.argv = ["vastpath", *sys.argv[1:]]
    try:
        cli()
    except SystemExit:
        pass
    total = time.process_time() - t0
    print(f"process CPU {total:.2f} s, compile {sum(own.values()):.2f} s", file=sys.stderr)
    for name, seconds in own.most_common(25):
        print(f"{seconds:7.3f}  {name}  ({len(signatures[name])} signatures)", file=sys.stderr)


if __name__ == "__main__":
    main()

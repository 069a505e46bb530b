"""Milliseconds per written-out DDPG update of phase 2's atomic learner ([400, 300], batch 64, 144-d observation,
one thread, subnormals flushed), three repeats of 300 updates after 50 to warm up: how fast this machine is.

    python docs/data/update_ms.py [FILL]        # FILL: transitions in the replay buffer (default 2000)

Run it alone, then two at once (``python docs/data/update_ms.py & python docs/data/update_ms.py; wait``), with
nothing else on the cores, to see what sharing the machine's cache and memory costs a worker.
"""

import json
import sys

import torch

from gim.bench.common import _filled, box_env
from gim.bench.learner import _update_ms
from gim.config import compose
from gim.ddpg import PolicyDDPG, make_ddpg, quiet_logger


def main(fill: int) -> None:
    d = compose(["budget=default", "method=im_morl"]).method.ddpg
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    model = _filled(make_ddpg(PolicyDDPG, box_env(), d, 0, "cpu"), fill)
    model.set_logger(quiet_logger())
    _update_ms(model, 50)
    print(json.dumps({"fill": fill, "update_ms": [round(_update_ms(model, 300), 3) for _ in range(3)]}))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)

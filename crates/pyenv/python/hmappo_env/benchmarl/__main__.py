"""``python -m hmappo_env.benchmarl algorithm=mappo task=hmappo/paper [hydra overrides…]``:
BenchMARL's own command line (``benchmarl/run.py``) with the hmappo tasks registered and this
package's yaml on hydra's search path. Every BenchMARL override works as there
(``experiment.max_n_frames=…``, ``task.prior=none``, ``seed=…``); the task's fields are those of
:class:`hmappo_env.benchmarl.TaskConfig`. Each evaluation also logs the evaluation episodes'
mean slot efficiency (``eval/hmappo/eta_per_s``), and with ``prior: heuristic`` the policy
starts at the heuristic (its output layer zeroed)."""

from __future__ import annotations

import sys

from hmappo_env.benchmarl.cli import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Real-time priority for the threads that keep a robot safe: the dead-man, the watchdog, the re-send.

Those threads sleep almost always and wake for a short burst of work; on a
busy machine what delays them is the OS running other processes
first. `raise_priority` asks the OS to run the calling thread ahead of
ordinary ones (round-robin real-time scheduling, as ros2_control's controller
manager asks for its loop), which needs the right to (root, or
CAP_SYS_NICE, or an rtprio limit). Without it the thread runs as before; the
answer says which. The thread still takes Python's GIL like any other: a
thread holding it is made to let go within the interpreter's switch interval
(5 ms), and the compiled plant lets go of it while it integrates.
"""

from __future__ import annotations

import os

__all__ = ["PRIORITY", "raise_priority"]

PRIORITY = 10
"""The real-time priority asked for (1..99): a low one, above every ordinary process."""


def raise_priority() -> bool:
    """Run the calling thread with real-time priority `PRIORITY` if the OS lets us: whether it did."""
    policy = getattr(os, "SCHED_RR", None)
    if policy is None:  # not on Linux
        return False
    try:
        os.sched_setscheduler(0, policy, os.sched_param(PRIORITY))  # 0: the calling thread
    except OSError:
        return False
    return True

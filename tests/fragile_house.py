"""A simulated house served over Zenoh that dies (exits at once) when asked to start its Nth action.

    python tests/fragile_house.py ENDPOINT N
"""

import os
import sys
from pathlib import Path

from semplan.execution.sim import SimRobot
from semplan.motion.roadmap import Roadmap
from semplan.runtime.zenoh_link import RobotServer, ZenohSettings
from semplan.world.loader import load_floorplan

ROOT = Path(__file__).resolve().parents[1]


class FragileServer(RobotServer):
    def __init__(self, *args, dies_at: int, **kwargs):
        self.dies_at, self.started = dies_at, 0
        super().__init__(*args, **kwargs)

    def _start(self, request, verb, target):
        self.started += 1
        if self.started >= self.dies_at:
            os._exit(3)
        return super()._start(request, verb, target)


if __name__ == "__main__":
    floorplan = load_floorplan(str(ROOT / "maps" / "house.yaml"))
    house = SimRobot(floorplan, Roadmap.build(floorplan, samples=800, k=12, seed=0))
    server = FragileServer(house, ZenohSettings(listen=(sys.argv[1],)), dies_at=int(sys.argv[2]))
    print("serving", flush=True)
    sys.stdin.read()  # until the test closes our stdin

"""A Zenoh router, as zenohd or ROS 2's rmw_zenohd is one, for tests on loopback (no zenohd binary is needed).

    python tests/zenoh_router.py ENDPOINT

It listens on ENDPOINT with rmw_zenohd's scouting (multicast off, gossip on),
prints one line when it is up, and runs until its standard input closes.
"""

import json
import sys

import zenoh

if __name__ == "__main__":
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps("router"))
    config.insert_json5("listen/endpoints", json.dumps([sys.argv[1]]))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "true")
    router = zenoh.open(config)
    print("routing", flush=True)
    sys.stdin.read()
    router.close()

"""The ground link flown from MAVSDK (its C++ core, in-process through the `mavsdk` Python
package from PyPI) as an application would: `hold`, a mission uploaded and started, and
`goto_location`. MAVSDK reads Braver as an ArduPilot fixed wing, so it sends ArduPlane's
modes (LOITER for hold, GUIDED then DO_REPOSITION for goto). pymavlink, a second ground
station on the same `udpin` link, sees what Braver does."""

import asyncio
import math
import os
import subprocess
import sys
import pathlib

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.asyncio.plugins.action.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission_raw.mission_raw import MissionRawAsync  # noqa: E402
from mavsdk.plugins.mission_raw import MissionItem  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from test_mavlink import HOME_LAT, HOME_LON, HOME_MSL, braver_binary, free_udp_port  # noqa: E402

M = mavutil.mavlink
METRES_PER_DEG_LAT = 110_790.0  # at 25.7 degrees north


def item(seq, north_m, east_m, frame=M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, z=50.0):
    """A MISSION_ITEM_INT waypoint, north and east of home."""
    lat = HOME_LAT + north_m / METRES_PER_DEG_LAT
    lon = HOME_LON + east_m / (111_320.0 * math.cos(math.radians(HOME_LAT)))
    return MissionItem(seq=seq, frame=frame, command=M.MAV_CMD_NAV_WAYPOINT, current=int(seq == 0),
                       autocontinue=1, param4=float("nan"), x=round(lat * 1e7), y=round(lon * 1e7), z=z,
                       mission_type=M.MAV_MISSION_TYPE_MISSION)


def test_mavsdk_holds_flies_a_mission_and_goes_to_a_point():
    port = free_udp_port()
    sim = subprocess.Popen(
        [braver_binary(), "sim", "--realtime", "--duration", "120", "--bank-deg", "0", "--pitch-deg", "0",
         "--mavlink", f"udpin:127.0.0.1:{port}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    spy = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=250)

    async def seen(type_, pred=lambda m: True, timeout=10.0):
        """The next message of a type that fits, as the second ground station gets it."""
        loop = asyncio.get_running_loop()
        end = loop.time() + timeout
        while loop.time() < end:
            spy.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            m = spy.recv_match(type=type_, blocking=False)
            if m is not None and pred(m):
                return m
            await asyncio.sleep(0.02)
        raise AssertionError(f"no {type_} fitting within {timeout} s")

    async def fly():
        config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
        async with Mavsdk(config) as mavsdk:
            await mavsdk.add_any_connection(f"udpout://127.0.0.1:{port}")
            system = await mavsdk.first_autopilot(timeout_s=15.0)
            assert system is not None
            await seen("HEARTBEAT", lambda m: m.custom_mode == 7)  # CRUISE
            action, mission = ActionAsync(system), MissionRawAsync(system)
            # hold: ArduPlane's LOITER.
            await action.hold()
            await seen("HEARTBEAT", lambda m: m.custom_mode == 12)
            # A two-waypoint mission with home as item 0 (ArduPilot's numbering, which MAVSDK's
            # raw missions leave to the application), started: AUTO, item 1 flown.
            await mission.upload_mission([item(0, 0.0, 0.0, M.MAV_FRAME_GLOBAL, HOME_MSL),
                                          item(1, 150.0, 0.0), item(2, 150.0, 150.0)])
            await mission.start_mission()
            await seen("HEARTBEAT", lambda m: m.custom_mode == 10)
            cur = await seen("MISSION_CURRENT", lambda m: m.mission_state == M.MISSION_STATE_ACTIVE)
            assert cur.seq == 1 and cur.total == 2, cur
            spy.mav.mission_request_list_send(1, 1)
            assert (await seen("MISSION_COUNT")).count == 3
            # goto_location: GUIDED, then DO_REPOSITION to a point 400 m north at 580 m above
            # sea level (40 m above home): GUIDED, circling it.
            await action.goto_location(HOME_LAT + 400.0 / METRES_PER_DEG_LAT, HOME_LON, HOME_MSL + 40.0,
                                       float("nan"))
            await seen("HEARTBEAT", lambda m: m.custom_mode == 15)
            nav = await seen("NAV_CONTROLLER_OUTPUT")
            assert nav.wp_dist > 100, nav
            await seen("NAV_CONTROLLER_OUTPUT", lambda m: m.alt_error < -5.0)  # going down to 40 m

    try:
        asyncio.run(fly())
    finally:
        sim.kill()
        sim.wait()

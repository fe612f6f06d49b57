"""A third-party EtherCAT master against `tpj emulate`: SOEM (through pysoem, which
ships SOEM compiled) over a veth pair into a network namespace of the test's own, two
emulated drives. SOEM must configure them as it configures real drives (config_init,
the SDO reads of config_map, complete access, distributed clocks, SAFE-OP, OP), get the
standard SDO abort for an absent object, and run CSP process data: enable both drives
(CiA 402), move them, and see them follow. Then SOEM is the bus of tpj's per-cycle API
(libtpj.so through ctypes): each cycle's inputs go to tpj_cycle_step and its commands
to the outputs; the trajectory runs to its end within the following-error limit, and a
stop requested mid-motion ends in the stop ramp with the drives disabled.

Run by scripts/test-all as root (it makes the namespace):
    TPJ_BIN=target/release/tpj TPJ_LIB=target/release/libtpj.so target/python/bin/python -m pytest tests/soem
"""

import ctypes
import math
import os
import struct
import subprocess
import time

import pysoem
import pytest

TPJ = os.environ.get("TPJ_BIN", "target/release/tpj")
LIBTPJ = os.environ.get("TPJ_LIB", "target/release/libtpj.so")
RX = struct.Struct("<Hiih")  # controlword, target position, velocity offset, torque offset
TX = struct.Struct("<HiihH")  # statusword, position, velocity, torque, error code


@pytest.fixture(scope="module")
def master():
    if os.geteuid() != 0:
        pytest.skip("needs root for the network namespace")
    tag = str(os.getpid())
    ns, host, guest = "tpjsoem" + tag, "tpjsm" + tag, "tpjsg" + tag
    run = lambda *a: subprocess.run(a, check=True)
    run("ip", "netns", "add", ns)
    emulator = None
    try:
        run("ip", "link", "add", host, "type", "veth", "peer", "name", guest, "netns", ns)
        run("ip", "link", "set", host, "up")
        run("ip", "-n", ns, "link", "set", guest, "up")
        emulator = subprocess.Popen(
            ["ip", "netns", "exec", ns, TPJ, "emulate", "--interface", guest, "--drives", "sim:2"],
            stderr=subprocess.PIPE,
        )
        time.sleep(0.5)
        m = pysoem.Master()
        m.open(host)
        yield m
        m.close()
    finally:
        if emulator is not None:
            emulator.send_signal(2)
            emulator.wait(timeout=10)
        subprocess.run(["ip", "link", "del", host], check=False)
        subprocess.run(["ip", "netns", "del", ns], check=False)


def reach_op(m):
    """From the SAFE-OP that config_map leaves to OP, with process data flowing."""
    assert m.state_check(pysoem.SAFEOP_STATE, 50000) == pysoem.SAFEOP_STATE
    m.state = pysoem.OP_STATE
    cycle(m)
    m.write_state()
    for _ in range(500):
        cycle(m)
        if m.state_check(pysoem.OP_STATE, 1000) == pysoem.OP_STATE:
            return
    raise AssertionError("the bus did not reach OP")


def cycle(m, sleep=0.001):
    m.send_processdata()
    m.receive_processdata(2000)
    time.sleep(sleep)


def test_soem_configures_maps_and_runs_csp(master):
    m = master
    assert m.config_init() == 2
    for s in m.slaves:
        assert (s.name, s.man, s.id) == ("tpj emulated servo", 0x0074706A, 0x402)

    s0 = m.slaves[0]
    # What SOEM and other masters read while configuring.
    assert struct.unpack("<I", s0.sdo_read(0x1000, 0))[0] == 0x00020192  # CiA 402 servo
    assert [s0.sdo_read(0x1C00, i)[0] for i in range(5)] == [4, 1, 2, 3, 4]
    assert s0.sdo_read(0x1008, 0) == b"tpj emulated servo"
    assert struct.unpack("<I", s0.sdo_read(0x1018, 1))[0] == 0x0074706A
    assert s0.sdo_read(0x1C12, 0, ca=True)[:4] == bytes([1, 0, 0x00, 0x16])  # CA: 0x1600
    with pytest.raises(pysoem.SdoError) as absent:
        s0.sdo_read(0x2FFF, 0)
    assert absent.value.abort_code == 0x06020000

    for s in m.slaves:
        s.sdo_write(0x6060, 0, bytes([8]))  # CSP
    assert m.config_map() == 2 * (RX.size + TX.size)
    assert all((len(s.output), len(s.input)) == (RX.size, TX.size) for s in m.slaves)
    assert m.config_dc()
    reach_op(m)

    # CiA 402: shutdown, switch on, enable operation, each with the target at the actual
    # position, until both drives report Operation enabled.
    def actual():
        return [TX.unpack(bytes(s.input)) for s in m.slaves]

    def command(controlword, targets):
        for s, t in zip(m.slaves, targets):
            s.output = RX.pack(controlword, t, 0, 0)

    start = [a[1] for a in actual()]
    for controlword in (0x06, 0x07, 0x0F):
        for _ in range(50):
            command(controlword, start)
            cycle(m)
    status = [a[0] for a in actual()]
    assert all(sw & 0x6F == 0x27 for sw in status), [hex(sw) for sw in status]

    # Move both drives 20000 counts in 200 cycles: they follow.
    for k in range(1, 201):
        command(0x0F, [p + 100 * k for p in start])
        cycle(m)
    for _ in range(50):
        cycle(m)
    moved = [a[1] - p for a, p in zip(actual(), start)]
    assert all(abs(d - 20000) < 200 for d in moved), moved
    assert all(a[4] == 0 for a in actual()), "no drive reports an error code"

    command(0x06, [a[1] for a in actual()])
    for _ in range(20):
        cycle(m)
    m.state = pysoem.INIT_STATE
    m.write_state()


# ---- tpj's per-cycle API through ctypes (the structs of include/tpj.h) ----------------


class Feedback(ctypes.Structure):
    _fields_ = [("statusword", ctypes.c_uint16), ("position", ctypes.c_int32),
                ("velocity", ctypes.c_int32), ("torque", ctypes.c_int16),
                ("error_code", ctypes.c_uint16), ("mapped", ctypes.c_uint32)]


class Command(ctypes.Structure):
    _fields_ = [("controlword", ctypes.c_uint16), ("target_position", ctypes.c_int32),
                ("velocity_offset", ctypes.c_int32), ("torque_offset", ctypes.c_int16)]


class CycleState(ctypes.Structure):
    _fields_ = [("phase", ctypes.c_int), ("time", ctypes.c_double), ("stop_status", ctypes.c_int)]


MAPPED_ALL = 1 | 2 | 4  # TPJ_FEEDBACK_VELOCITY | _TORQUE | _ERROR_CODE
PHASE_MOVING, PHASE_SETTLING, PHASE_STOPPING, PHASE_DONE = 2, 3, 4, 6
TPJ_OK, TPJ_ERR_STOPPED = 0, 14
COUNTS_PER_RAD = 1048576 / (2 * math.pi)  # tpj_joint_drive_default's, and the emulator's
ARM2 = (b"<robot name='arm2'><link name='base'/>"
        b"<link name='a'><inertial><origin xyz='0.2 0 0'/><mass value='2'/>"
        b"<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
        b"<link name='b'><inertial><origin xyz='0.1 0 0'/><mass value='1'/>"
        b"<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
        b"<joint name='j1' type='revolute'><parent link='base'/><child link='a'/><axis xyz='0 0 1'/>"
        b"<limit lower='-3' upper='3' effort='50' velocity='2'/></joint>"
        b"<joint name='j2' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
        b"<origin xyz='0.4 0 0'/><limit lower='-3' upper='3' effort='50' velocity='2'/></joint></robot>")


def plan(lib, waypoints):
    """A torque-limited trajectory of the two-joint arm through `waypoints` (2 x 2)."""
    robot, path, traj = ctypes.c_void_p(), ctypes.c_void_p(), ctypes.c_void_p()
    assert lib.tpj_robot_parse_urdf(ARM2, len(ARM2), None, None, ctypes.byref(robot)) == TPJ_OK
    w = (ctypes.c_double * 4)(*[v for row in waypoints for v in row])
    assert lib.tpj_path_from_waypoints(w, 2, 2, ctypes.byref(path)) == TPJ_OK
    assert lib.tpj_plan(robot, path, None, ctypes.byref(traj)) == TPJ_OK
    lib.tpj_path_free(path)
    lib.tpj_robot_free(robot)
    return traj


def bring_up(m):
    assert m.config_init() == 2
    for s in m.slaves:
        s.sdo_write(0x6060, 0, bytes([8]))  # CSP
    m.config_map()
    m.config_dc()
    reach_op(m)


def run_cycle(m, lib, traj, stop_at=None):
    """tpj_cycle_step on SOEM's process image until the execution is done: the phases
    seen, the last state, the largest |actual - target sent two cycles before| (rad),
    the last statuswords. `stop_at`: request a stop once the trajectory time passes it."""
    handle = ctypes.c_void_p()
    assert lib.tpj_cycle_new(traj, None, 2, ctypes.byref(handle)) == TPJ_OK
    feedback, commands, state = (Feedback * 2)(), (Command * 2)(), CycleState()
    sent, phases, worst = [], set(), 0.0
    expected_wkc = m.expected_wkc
    for _ in range(20000):
        wkc = m.receive_processdata(2000)
        for f, s in zip(feedback, m.slaves):
            sw, pos, vel, torque, error = TX.unpack(bytes(s.input))
            f.statusword, f.position, f.velocity, f.torque, f.error_code = sw, pos, vel, torque, error
            f.mapped = MAPPED_ALL
        status = lib.tpj_cycle_step(handle, int(wkc == expected_wkc), 0, feedback, commands, ctypes.byref(state))
        assert status == TPJ_OK
        # While streaming, the inputs answer the command sent two cycles before.
        if state.phase in (PHASE_MOVING, PHASE_SETTLING) and wkc == expected_wkc:
            worst = max(worst, max(abs(f.position - t) for f, t in zip(feedback, sent[-2])) / COUNTS_PER_RAD)
        sent.append([c.target_position for c in commands])
        for c, s in zip(commands, m.slaves):
            s.output = RX.pack(c.controlword, c.target_position, c.velocity_offset, c.torque_offset)
        m.send_processdata()
        phases.add(state.phase)
        if stop_at is not None and state.time > stop_at:
            lib.tpj_cycle_request_stop(handle)
            stop_at = None
        if state.phase == PHASE_DONE:
            break
        time.sleep(0.001)
    lib.tpj_cycle_free(handle)
    return phases, state, worst, [f.statusword for f in feedback]


def test_soem_is_the_bus_of_tpj_cycle_step(master):
    m = master
    lib = ctypes.CDLL(LIBTPJ)
    lib.tpj_cycle_request_stop.argtypes = [ctypes.c_void_p]
    for name in ("tpj_path_free", "tpj_robot_free", "tpj_trajectory_free", "tpj_cycle_free"):
        getattr(lib, name).argtypes = [ctypes.c_void_p]
    lib.tpj_plan.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.tpj_cycle_new.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    lib.tpj_cycle_step.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32, ctypes.c_void_p,
                                   ctypes.c_void_p, ctypes.c_void_p]
    bring_up(m)
    # There and back from where the drives stand (the first test moved them).
    cycle(m)
    start = [TX.unpack(bytes(s.input))[1] / COUNTS_PER_RAD for s in m.slaves]
    end = [start[0] + 0.6, start[1] - 0.4]
    there, back = plan(lib, [start, end]), plan(lib, [end, start])
    duration = ctypes.c_double()
    lib.tpj_trajectory_duration.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    assert lib.tpj_trajectory_duration(there, ctypes.byref(duration)) == TPJ_OK

    phases, state, worst, statuswords = run_cycle(m, lib, there)
    assert state.phase == PHASE_DONE and state.stop_status == TPJ_OK, (state.phase, state.stop_status)
    assert abs(state.time - duration.value) < 1e-9
    assert 0.0 < worst < 0.05, f"following error {worst} rad"  # the default limit
    assert all(sw & 0x4F == 0x40 for sw in statuswords), [hex(sw) for sw in statuswords]

    phases, state, worst, statuswords = run_cycle(m, lib, back, stop_at=0.3 * duration.value)
    assert PHASE_STOPPING in phases
    assert state.phase == PHASE_DONE and state.stop_status == TPJ_ERR_STOPPED, state.stop_status
    assert state.time < duration.value
    assert all(sw & 0x4F == 0x40 for sw in statuswords), [hex(sw) for sw in statuswords]
    lib.tpj_trajectory_free(there)
    lib.tpj_trajectory_free(back)
    m.state = pysoem.INIT_STATE
    m.write_state()

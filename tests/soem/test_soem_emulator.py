"""A third-party EtherCAT master against `tpj emulate`: SOEM (through pysoem, which
ships SOEM compiled) over a veth pair into a network namespace of the test's own, two
emulated drives. SOEM must configure them as it configures real drives (config_init,
the SDO reads of config_map, complete access, distributed clocks, SAFE-OP, OP), get the
standard SDO abort for an absent object, and run CSP process data: enable both drives
(CiA 402), move them, and see them follow.

Run by scripts/test-all as root (it makes the namespace):
    TPJ_BIN=target/release/tpj target/python/bin/python -m pytest tests/soem
"""

import os
import struct
import subprocess
import time

import pysoem
import pytest

TPJ = os.environ.get("TPJ_BIN", "target/release/tpj")
RX = struct.Struct("<HiiH")  # controlword, target position, velocity offset, torque offset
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
    assert m.state_check(pysoem.SAFEOP_STATE, 50000) == pysoem.SAFEOP_STATE

    m.state = pysoem.OP_STATE
    cycle(m)
    m.write_state()
    for _ in range(500):
        cycle(m)
        if m.state_check(pysoem.OP_STATE, 1000) == pysoem.OP_STATE:
            break
    assert m.read_state() == pysoem.OP_STATE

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

"""Input files: only regular files of bounded size are read, and every refusal is one
line naming the file (no hang on a FIFO, no MemoryError on /dev/zero, no traceback)."""

import os
import subprocess
import sys
import time

import pytest

import stringnet as sn
from stringnet.inputs import MAX_INPUT_BYTES, read_input, read_toml


def cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "stringnet", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def bad_files(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    huge = tmp_path / "huge.toml"
    with huge.open("wb") as f:  # sparse: nothing is written but its size
        f.truncate(MAX_INPUT_BYTES + 1)
    latin = tmp_path / "latin1.toml"
    latin.write_bytes(b'name = "caf\xe9"\n')
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 50_000 + "]" * 50_000 + "\n")
    return {
        "/dev/zero": ("/dev/zero", "not a regular file (a character device)"),
        "fifo": (str(fifo), "not a regular file (a FIFO)"),
        "directory": (str(tmp_path), "not a regular file (a directory)"),
        "huge": (str(huge), f"{MAX_INPUT_BYTES + 1} bytes, more than the {MAX_INPUT_BYTES} an input file may have"),
        "missing": (str(tmp_path / "none.toml"), "no such file"),
        "latin1": (str(latin), "not UTF-8 text (byte 0xe9 at offset 11)"),
        "deep": (str(deep), "not valid TOML: arrays or tables nested too deeply"),
    }


CASES = ["/dev/zero", "fifo", "directory", "huge", "missing", "latin1", "deep"]


@pytest.mark.parametrize("case", CASES)
def test_read_toml_refuses_with_the_file_and_the_reason(bad_files, case):
    path, reason = bad_files[case]
    with pytest.raises(ValueError) as err:
        read_toml(path)
    assert str(err.value) == f"{path}: {reason}"


@pytest.mark.parametrize("command", ["run", "params", "sweep"])
@pytest.mark.parametrize("case", ["/dev/zero", "fifo", "directory", "huge", "latin1"])
def test_every_command_exits_2_with_one_line(bad_files, command, case):
    path, reason = bad_files[case]
    res = cli(command, path)
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip() == f"stringnet {command}: {path}: {reason}"


def test_a_campaign_whose_base_is_not_a_regular_file_is_refused(tmp_path):
    os.mkfifo(tmp_path / "base.toml")
    path = tmp_path / "c.toml"
    path.write_text('[campaign]\nname = "c"\nbase = "base.toml"\nruns_per_cell = 1\nmaster_seed = 1\n[grid]\nnoise = [0.0]\n')
    res = cli("sweep", str(path), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and res.stderr.strip().endswith("base.toml: not a regular file (a FIFO)"), res.stderr


def test_a_regular_file_within_the_cap_is_read_whole(tmp_path):
    path = tmp_path / "ok.bin"
    path.write_bytes(b"\x00\xff" * 1000)
    assert read_input(path) == b"\x00\xff" * 1000
    with pytest.raises(ValueError, match=r"2000 bytes, more than the 1999 an input file may have"):
        read_input(path, limit=1999)
    assert len(sn.load_scenario(sn.bundled_scenario()).attacker_positions) == 4  # the bundled file, through the same reader


@pytest.mark.parametrize("case", ["/dev/zero", "fifo", "huge"])
def test_the_signing_key_is_read_the_same_way(bad_files, case):
    from stringnet.bridge.link import BridgeInputError, read_signing_key

    path, reason = bad_files[case]
    if case == "huge":
        reason = f"{MAX_INPUT_BYTES + 1} bytes, more than the {1 << 20} an input file may have"
    with pytest.raises(BridgeInputError) as err:
        read_signing_key(path)
    assert str(err.value) == f"--signing-key {path}: {reason}"


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_output_that_is_a_file_is_refused_before_anything_runs(tmp_path, command):
    taken = tmp_path / "taken"
    taken.write_text("mine\n")
    target = sn.bundled_scenario() if command == "run" else "frontier"
    start = time.monotonic()
    res = cli(command, str(target), "--out", str(taken))
    assert res.returncode == 2 and res.stderr.strip() == f"stringnet {command}: --out {taken}: exists and is not a directory"
    assert res.stdout == "" and taken.read_text() == "mine\n"  # nothing ran, nothing was touched
    assert time.monotonic() - start < 30


def test_the_bridge_checks_its_output_before_any_vehicle_arms(tmp_path):
    from stringnet.bridge.link import BridgeInputError
    from stringnet.bridge.runner import Bridge, BridgeConfig

    taken = tmp_path / "taken"
    taken.write_text("mine\n")
    copter = sn.bundled_scenario("copter")
    cfg = BridgeConfig(scenario=copter, defenders=[f"udpin:127.0.0.1:{14550 + k}" for k in range(4)], out=taken)
    with pytest.raises(BridgeInputError, match=rf"^--out {taken}: exists and is not a directory$"):
        Bridge(cfg)


# Found by tests/test_input_mutations.py (issue 11): the smallest inputs that showed them.

@pytest.mark.parametrize(
    "text, message",
    [
        # A newline or a CR in a key split the one-line error that names it.
        ('[attackers]\n"a\\nb" = true\n', r"attackers.a\nb: a key must be printable text (no control characters or line breaks)"),
        ('"cr\\rkey" = 1\n', r"cr\rkey: a key must be printable text (no control characters or line breaks)"),
        # 900 dotted parts parse (TOML nests them without recursion) and then overflowed
        # every recursive walk: a campaign's copy of its base, its overrides, its grid.
        # (now refused before parsing: see test_a_file_the_parser_would_choke_on_is_refused_first)
        ("[overrides" + ".n" * 31 + "]\nx = [[[1]]]\n", "overrides.n.n.n...(33 levels): nested more than 32 tables or arrays deep"),
        ("x = " + "[" * 40 + "]" * 40 + "\n", "x[0][0][0]...(33 levels): nested more than 32 tables or arrays deep"),
        # tomllib's int() of a literal past Python's 4300 digits is a ValueError of its own,
        # which the CLI printed without the file.
        ("x = 1" + "0" * 5000 + "\n", "not valid TOML: an integer of more than 4300 digits"),
        # Integers no double holds: math.isfinite raised OverflowError in the campaign's checks.
        ("[perturb]\nobstacle_jitter = 1" + "0" * 400 + "\n", "perturb.obstacle_jitter: an integer of 401 digits, beyond any double (at most 1.798e+308)"),
        ("[grid]\nn_defenders = [2, -1" + "0" * 309 + "]\n", "grid.n_defenders[1]: an integer of 310 digits, beyond any double (at most 1.798e+308)"),
    ],
)
def test_what_the_readers_after_tomllib_could_not_name_or_walk_is_refused_naming_the_file(tmp_path, text, message):
    path = tmp_path / "odd.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        read_toml(path)
    assert str(err.value) == f"{path}: {message}"


@pytest.mark.parametrize("command", ["params", "sweep"])
def test_a_key_with_a_line_break_or_a_deep_table_is_one_line_and_status_2(tmp_path, command):
    from stringnet.cli import main

    text = sn.bundled_scenario().read_text() if command == "params" else (
        '[campaign]\nname = "c"\nbase = "cdc2019"\nruns_per_cell = 1\nmaster_seed = 1\n[grid]\nnoise = [0.0]\n')
    for extra in ('\n[simulation."a\\nb"]\nx = 1\n', "\n[grid" + ".n" * 2000 + "]\nx = [1]\n"):
        path = tmp_path / "odd.toml"
        path.write_text(text + extra)
        res = cli(command, str(path), *(["--out", str(tmp_path / "o")] if command == "sweep" else []))
        assert res.returncode == 2 and res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
        assert res.stderr.startswith(f"stringnet {command}: {path}: "), res.stderr


def test_a_field_count_past_what_can_be_drawn_is_refused_before_anything_is_drawn(tmp_path):
    # [5, 2^31 - 1] defenders drew 1.4e9 ring angles: a 10 GiB allocation, a traceback.
    path = tmp_path / "c.toml"
    path.write_text('[campaign]\nname = "c"\nbase = "cdc2019"\nruns_per_cell = 1\nmaster_seed = 1\n'
                    '[field]\nn_defenders = [5, 2147483647]\n[grid]\n"field.defender_start" = ["near_p"]\n')
    res = cli("sweep", str(path), "--out", str(tmp_path / "o"), timeout=30)
    assert res.returncode == 2, res.stderr
    assert res.stderr == f"stringnet sweep: {path}: field.n_defenders: must be at most 100, got [5, 2147483647]\n"


def test_a_field_key_beyond_any_double_is_a_field_error_not_an_overflow():
    # A file's 10^400 is refused by read_toml now; a dict given to the API reached
    # math.isfinite, which raised OverflowError.
    from stringnet.fields import FieldError, check_field_keys

    with pytest.raises(FieldError, match=r"^field\.attacker_speed: must be a number or a range \[lo, hi\]"):
        check_field_keys({"attacker_speed": 10**400})


@pytest.mark.parametrize(
    "key, value, shown",
    [
        # math.isfinite(10^400) raised OverflowError in load_campaign: a traceback.
        ("perturb.obstacle_jitter", "1" + "0" * 400, "an integer of 401 digits"),
        # A 4300-digit runs_per_cell (tomllib's most) times the cells was printed with str():
        # \"Exceeds the limit (4300 digits)\" without the file.
        ("campaign.runs_per_cell", "1" + "0" * 4299, "an integer of 4300 digits"),
    ],
)
def test_an_integer_beyond_any_double_in_a_campaign_is_one_line_naming_the_file_and_key(tmp_path, key, value, shown):
    head = {"campaign.runs_per_cell": "1", "perturb.obstacle_jitter": "10.0"}
    head[key] = value
    path = tmp_path / "c.toml"
    path.write_text(f'[campaign]\nname = "c"\nbase = "cdc2019"\nruns_per_cell = {head["campaign.runs_per_cell"]}\n'
                    f'master_seed = 1\n[perturb]\nobstacle_jitter = {head["perturb.obstacle_jitter"]}\n[grid]\nnoise = [0.0]\n')
    res = cli("sweep", str(path), "--out", str(tmp_path / "o"))
    assert res.returncode == 2, res.stderr
    assert res.stderr == f"stringnet sweep: {path}: {key}: {shown}, beyond any double (at most 1.798e+308)\n"


# Issue 22, finding 8: what tomllib spends too long or too much memory on is refused on the
# raw text first, so that no file within the size cap takes more than 1 GB or 10 s to refuse.

REFUSE = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))  # 1 GiB: the red team's key took 3.8 GB
from stringnet.cli import main
sys.exit(main(sys.argv[1:]))
"""


def refused_within(args, seconds=10.0):
    started = time.monotonic()
    res = subprocess.run([sys.executable, "-c", REFUSE, *args], capture_output=True, text=True, timeout=60)
    return res, time.monotonic() - started


CAMPAIGN = '[campaign]\nname = "c"\nbase = "{base}"\nruns_per_cell = 1\nmaster_seed = 1\n[grid]\nnoise = [0.0]\n'


@pytest.mark.parametrize("where", ["scenario", "campaign", "base"])
def test_a_key_of_thousands_of_dotted_parts_is_refused_before_the_parser_in_little_memory(tmp_path, where):
    # 60 KB: one key of 30,000 parts (a MemoryError traceback at 3.8 GB inside tomllib).
    key = "\n[strategy." + ".".join(["n"] * 30_000) + "]\nx = 1\n"
    scenario = tmp_path / "s.toml"
    scenario.write_text(sn.bundled_scenario().read_text() + (key if where != "campaign" else ""))
    campaign = tmp_path / "c.toml"
    campaign.write_text(CAMPAIGN.format(base=scenario.name if where == "base" else "cdc2019")
                        + (key.replace("strategy", "grid") if where == "campaign" else ""))
    faulty = campaign if where == "campaign" else scenario
    args = ["params", str(scenario)] if where == "scenario" else ["sweep", str(campaign), "--out", str(tmp_path / "o")]
    res, took = refused_within(args)
    line = sum(1 for _ in faulty.read_text().splitlines()) - 1
    assert res.returncode == 2 and res.stderr == (f"stringnet {args[0]}: {faulty}: line {line}: a dotted key of more "
                                                  "than 32 parts (nested more than 32 tables deep)\n"), res.stderr
    assert took < 10.0, took


def test_a_dotted_key_of_32_parts_or_a_few_dots_in_strings_is_no_key_of_too_many(tmp_path):
    path = tmp_path / "ok.toml"
    path.write_text('"a.b" . c = 1\n[' + " . ".join(["t"] * 31) + "]\nx = 1.5\nnote = 'a.b.c, 1.2.3.4, ...'\n")
    data = read_toml(path)
    node = data
    for _ in range(31):
        node = node["t"]
    assert node == {"x": 1.5, "note": "a.b.c, 1.2.3.4, ..."} and data["a.b"] == {"c": 1}
    path.write_text("[" + " . ".join(["t"] * 33) + "]\nx = 1.5\n")
    with pytest.raises(ValueError, match=r": line 1: a dotted key of more than 32 parts"):
        read_toml(path)


def test_more_values_than_a_scenario_holds_are_refused_before_the_parser(tmp_path):
    from stringnet.inputs import MAX_TOKENS

    # 2 MB of one-digit values: tomllib takes about 3 microseconds each, 16 MiB of them a minute.
    path = tmp_path / "many.toml"
    path.write_text("x = [" + "1," * MAX_TOKENS + "1]\n")
    res, took = refused_within(["params", str(path)])
    assert res.returncode == 2 and res.stderr == (f"stringnet params: {path}: {MAX_TOKENS + 3} values, separators and "
                                                  f"lines, more than the {MAX_TOKENS} an input file may have\n")
    assert took < 10.0, took
    # The README's largest scenario fits: 10^5 attackers' positions and velocities.
    pairs = ", ".join(["[1.5, -2.25]"] * 100_000)
    big = tmp_path / "big.toml"
    big.write_text(f"[attackers]\npositions = [{pairs}]\nvelocities = [{pairs}]\n")
    assert len(read_toml(big)["attackers"]["velocities"]) == 100_000

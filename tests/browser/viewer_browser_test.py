#!/usr/bin/env python3
"""The episode viewer (issue 17) in a real browser: Debian's chromium, headless.

Writes traces with `sert simulate --trace` (a planner, comm loss and a failure) and
`sert eval --trace` (the committed paper-small model flown as SERT-DQN+ under comm loss, so
the UGV predicts and UAVs fly home), turns each into a page with `sert view`, loads the page
at #step=K for several K (the page's seek, the slider's code path) and checks that what the
page shows (covered cells, overlap, connected UAVs, step reward, return, predicted and
reverted cells, each UAV's cell and state) equals the trace after K steps. Screenshots at
1280x800 and at phone width (390x844) must not be blank, and the phone-width page must not
scroll sideways. Exit 77 (ctest: skipped) only when chromium is not installed
(scripts/install-deps installs it).

usage: viewer_browser_test.py SERT_BINARY WORK_DIR
"""
import csv
import html.parser
import os
import shutil
import struct
import subprocess
import sys
import zlib

SKIP = 77


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run(args, **kw):
    p = subprocess.run(args, capture_output=True, text=True, timeout=240, **kw)
    if p.returncode != 0:
        sys.exit(f"FAIL: {' '.join(args)} exited {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def browser(chrome, work, url, *extra):
    profile = os.path.join(work, "profile")
    args = [chrome, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--disable-extensions", "--disable-dev-shm-usage", "--hide-scrollbars",
            f"--user-data-dir={profile}", *extra, url]
    p = subprocess.run(args, capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        sys.exit(f"FAIL: chromium exited {p.returncode}: {p.stderr.strip()[-2000:]}")
    return p.stdout


class Dom(html.parser.HTMLParser):
    """The ids, attributes and text of the dumped DOM that the checks read."""

    def __init__(self):
        super().__init__()
        self.by_id = {}
        self.uavs = []
        self.root = {}
        self.body = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "html":
            self.root = a
        if tag == "body":
            self.body = a
        if "id" in a:
            self.by_id[a["id"]] = a
        if tag == "tr" and a.get("class") == "uav":
            self.uavs.append(a)


def read_trace(path, episode):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if int(r["episode"]) == episode]
    layout = dict(w.split("=", 1) for w in rows[0]["layout"].split(" "))
    cells = lambda s: [tuple(map(int, c.split(":"))) for c in s.split(";")] if s else []
    starts = cells(layout["starts"])
    steps = []
    for r in rows:
        s = int(r["step"])
        if s == len(steps):
            steps.append([])
        steps[s].append(r)
    return starts, steps, cells


def expected(starts, steps, cells, k):
    """What the page must show after k steps, from the trace's own columns."""
    n = len(starts)
    pos = [tuple(s) for s in starts]
    state = ["start"] * n
    flew = {int(r["uav"]) for r in steps[0]} if steps else set()
    overlap = 0
    ret = 0.0
    reverted = 0
    layer = [set() for _ in range(n)]
    for s in range(k):
        for r in steps[s]:
            i = int(r["uav"])
            pos[i] = (int(r["row"]), int(r["col"]))
            overlap += int(r["overlap"])
            ret += float(r["reward"])
            reverted += len(cells(r["reverted"]))
            layer[i] |= set(cells(r["predicted"]))
            if int(r["pred_row"]) < 0:
                layer[i] = set()
            if r["alive"] == "0":
                state[i] = "failed"
            elif r["returned"] == "1":
                state[i] = "returned"
            elif state[i] not in ("failed", "returned"):
                state[i] = ("linked" if r["connected"] == "1" else
                            "relayed" if r["heard"] == "1" else "lost")
    for i in range(n):
        if steps and i not in flew:
            state[i] = "failed"
    e = {"overlap": overlap, "return": ret, "reverted": reverted, "pos": pos, "state": state,
         "predicted": sum(len(x) for x in layer)}
    if k == 0:
        e["covered"] = len(set(pos))
    else:
        last = steps[k - 1]
        e["covered"] = int(last[-1]["covered"])
        e["connected"] = sum(1 for r in last if r["connected"] == "1" and r["alive"] == "1")
        e["reward"] = sum(float(r["reward"]) for r in last)
    return e


def check_step(chrome, work, page, trace, episode, k, failures):
    starts, steps, cells = trace
    dom = Dom()
    dom.feed(browser(chrome, work, f"file://{page}#step={k}", "--window-size=1280,800",
                     "--dump-dom"))
    want = expected(starts, steps, cells, k)
    where = f"{os.path.basename(page)} step {k}"

    def value(id_):
        if id_ not in dom.by_id:
            failures.append(f"{where}: no #{id_} in the page")
            return None
        return dom.by_id[id_].get("data-value")

    def same(name, got, want_):
        if got != want_:
            failures.append(f"{where}: {name} shows {got!r}, the trace says {want_!r}")

    same("step", dom.body.get("data-k"), str(k))
    same("covered", value("f-covered"), str(want["covered"]))
    same("overlap", value("f-overlap"), str(want["overlap"]))
    same("predicted cells", value("f-predicted"), str(want["predicted"]))
    same("reverted cells", value("f-reverted"), str(want["reverted"]))
    # Rewards are float32 sums: the page adds them in double, as the check does.
    got_ret = float(value("f-return") or "nan")
    if not abs(got_ret - want["return"]) <= 1e-6 * max(1.0, abs(want["return"])):
        failures.append(f"{where}: return shows {got_ret}, the trace says {want['return']}")
    if k > 0:
        same("connected UAVs", value("f-connected"), str(want["connected"]))
        got_rw = float(value("f-reward") or "nan")
        if not abs(got_rw - want["reward"]) <= 1e-6:
            failures.append(f"{where}: step reward {got_rw}, the trace says {want['reward']}")
    same("UAV rows", len(dom.uavs), len(starts))
    for u in dom.uavs:
        i = int(u["data-uav"])
        same(f"UAV {i} cell", (int(u["data-row"]), int(u["data-col"])), want["pos"][i])
        same(f"UAV {i} state", u["data-status"], want["state"][i])
    return want


def png_pixels(path):
    """Width, height and the set of distinct RGB(A) pixels' counts of an 8-bit PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"FAIL: {path} is not a PNG")
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", chunk[:10])
            if depth != 8 or ctype not in (2, 6):
                sys.exit(f"FAIL: {path}: unexpected PNG format (depth {depth}, type {ctype})")
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    prev = bytearray(stride)
    counts = {}
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        for x in range(0, stride, bpp * 2):  # every other pixel is plenty
            px = bytes(line[x:x + 3])
            counts[px] = counts.get(px, 0) + 1
        prev = line
    return w, h, counts


def check_screenshot(chrome, work, page, width, height, failures):
    shot = os.path.join(work, f"shot_{width}x{height}.png")
    if os.path.exists(shot):
        os.remove(shot)
    browser(chrome, work, f"file://{page}#step=3", f"--window-size={width},{height}",
            f"--screenshot={shot}")
    w, h, counts = png_pixels(shot)
    total = sum(counts.values())
    top = max(counts.values())
    print(f"screenshot {width}x{height}: {w}x{h} px, {len(counts)} colours, "
          f"{100 * (1 - top / total):.1f} % off the background")
    if (w, h) != (width, height):
        failures.append(f"screenshot {width}x{height} is {w}x{h}")
    if len(counts) < 8 or top > 0.97 * total:
        failures.append(f"screenshot {width}x{height} is blank: {len(counts)} colours")
    dom = Dom()
    dom.feed(browser(chrome, work, f"file://{page}#step=3", f"--window-size={width},{height}",
                     "--dump-dom"))
    if dom.root.get("data-fits") != "1":
        failures.append(f"at {width}x{height} the page is wider than the window")


def main():
    sert, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    chrome = chromium()
    if chrome is None:
        print("SKIPPED: chromium is not installed (scripts/install-deps installs it)")
        return SKIP
    source = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    loss = ("faults.comm_loss=[{uav = 1, start_step = 2, end_step = 9}]")
    run([sert, "simulate", "--preset", "paper-large", "--planner", "greedy", "--episodes", "2",
         "--seed", "5", "--set", loss, "--set",
         "faults.failure=[{uav = 3, at_step = 6, after_cells = -1}]", "--out",
         os.path.join(work, "sim"), "--trace", os.path.join(work, "sim.csv")])
    run([sert, "eval", "--run", os.path.join(source, "models", "paper-small"), "--algo",
         "sert-dqn+", "--episodes", "2", "--seed", "3", "--set", loss, "--set",
         "faults.max_loss_s=30", "--out", os.path.join(work, "eval"), "--trace",
         os.path.join(work, "eval.csv")])
    failures = []
    probed = 0
    all_states = set()
    most_predicted = 0
    for name, episode in (("sim", 1), ("eval", 0)):
        page = os.path.join(work, f"{name}.html")
        run([sert, "view", os.path.join(work, f"{name}.csv"), "--episode", str(episode),
             "--out", page])
        trace = read_trace(os.path.join(work, f"{name}.csv"), episode)
        steps = len(trace[1])
        ks = sorted({0, 1, 2, 3, 5, 7, 9, 10, steps // 2, steps - 1, steps})
        seen = set()
        for k in (k for k in ks if 0 <= k <= steps):
            want = check_step(chrome, work, page, trace, episode, k, failures)
            seen |= set(want["state"])
            most_predicted = max(most_predicted, want["predicted"])
            probed += 1
        all_states |= seen
        print(f"{name}: episode {episode}, {steps} steps, probed {ks}, states {sorted(seen)}")
    # The probed steps show every kind of state, and a prediction: the checks are not vacuous.
    for state in ("linked", "lost", "failed", "returned"):
        if state not in all_states:
            failures.append(f"no probed step shows a UAV {state}")
    if most_predicted == 0:
        failures.append("no probed step shows a predicted cell")
    check_screenshot(chrome, work, os.path.join(work, "sim.html"), 1280, 800, failures)
    check_screenshot(chrome, work, os.path.join(work, "eval.html"), 390, 844, failures)
    for f in failures:
        print("FAIL:", f)
    print(f"{probed} steps probed, {len(failures)} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

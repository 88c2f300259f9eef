"""Checks for tests/test_view.sh.

view_check.py page VIEW.html JOB NAME...
    the page is self-contained (outside its embedded data: no URL, no src,
    no href but data:, no script loading anything) and names the job and
    every shape.
view_check.py selftest DOM RESULT.json MAPDIR MAX_TRIANGLES
    DOM is chromium's --dump-dom of VIEW.html#selftest: the self-check
    passed for every shape; the vertex ids it marked after a click on shape
    0 and one on the last shape are those of the per-vertex maps fetched
    into MAPDIR (MAPDIR/K-L.txt: map K -> L), composed through shape 0; no
    shape shows more than MAX_TRIANGLES triangles; the list of suspected
    flips is the result's, and after the click on the last shape exactly its
    suspect pairs are outlined."""
import html
import json
import re
import sys


def die(msg):
    sys.exit("view_check: " + msg)


def page(path, job, names):
    text = open(path, encoding="ascii").read()  # the page is plain ASCII
    start = text.index("window.MSC_DATA = ")
    end = text.index("</script>", start)
    code = text[:start] + text[end:]
    for bad in ("http:", "https:", "ftp:", "src=", "url(", "@import", "fetch(",
                "XMLHttpRequest", "WebSocket", "import(", "<iframe", "<img", "<object"):
        if bad in code:
            die("%s: the page outside its data holds %r" % (path, bad))
    hrefs = re.findall(r'href="([^"]*)"', code)
    if any(h != "data:," for h in hrefs):
        die("%s: links to %s" % (path, hrefs))
    if "default-src 'none'" not in code:
        die("%s: no Content-Security-Policy forbidding loads" % path)
    data = json.loads(text[start + len("window.MSC_DATA = "):end].rstrip().rstrip(";"))
    if data["job"] != job or [s["name"] for s in data["shapes"]] != names:
        die("%s: job %s, shapes %s; expected %s, %s" % (path, data["job"],
            [s["name"] for s in data["shapes"]], job, names))
    print("self-contained, %d bytes, job %s, %d shapes named" % (len(text), job, len(names)))


def read_map(mapdir, k, l):
    return [int(x) for x in open("%s/%d-%d.txt" % (mapdir, k, l))]


def selftest(dom_path, result_path, mapdir, max_triangles):
    dom = open(dom_path, encoding="utf-8").read()
    r = json.load(open(result_path))
    M = len(r["shapes"])
    m = re.search(r"<title>([^<]*)</title>", dom)
    title = html.unescape(m.group(1)) if m else ""
    want = "SELFTEST PASS shapes=%d coloured=%d marked=%d " % (M, M, M - 1)
    if not title.startswith(want):
        die("self-check: %r, expected it to start with %r" % (title[:600], want))
    f = dict(re.findall(r"(\w+)=(\S+)", title.split(" problems:")[0]))
    clicks = re.findall(r"click=(\d+):(\d+) ids=([\d,]+)", title)
    if len(clicks) != 2:
        die("self-check: no two clicks in %r" % title)
    tmax = int(f["max_triangles"])
    if tmax > max_triangles:
        die("a shape shows %d triangles, over %d" % (tmax, max_triangles))
    maps0 = {l: read_map(mapdir, 0, l) for l in range(1, M)}
    for k, v, ids in clicks:
        k, v, ids = int(k), int(v), [int(x) for x in ids.split(",")]
        if len(ids) != M or ids[k] != v:
            die("click on %d: ids %s" % (k, ids))
        u = v if k == 0 else read_map(mapdir, k, 0)[v]
        expect = [u if l == 0 else v if l == k else maps0[l][u] for l in range(M)]
        if ids != expect:
            die("click on vertex %d of shape %d marked %s, the maps say %s" % (v, k, ids, expect))
    flips = sorted((p["from"], p["to"]) for p in r["pairs"] if p["flip_suspect"])
    m = re.search(r'<div id="flips"[^>]*>([^<]*)</div>', dom)
    shown = sorted((int(a), int(b)) for a, b in re.findall(r"(\d+)\u2013(\d+)", m.group(1) if m else ""))
    if shown != flips or (not flips and "none" not in (m.group(1) if m else "")):
        die("suspected flips listed %s, the result has %s" % (shown, flips))
    last = M - 1
    outlined = len(re.findall(r'class="lab flip"', dom))
    expect = sum(1 for a, b in flips if last in (a, b))
    if outlined != expect:
        die("after a click on shape %d, %d cells outlined as flips, expected %d" % (last, outlined, expect))
    names = [s["name"] for s in r["shapes"]]
    for k, n in enumerate(names):
        if ("#%d %s" % (k, n)) not in dom:
            die("shape %d's name %s is not shown" % (k, n))
    if ("job %s" % r["job"]) not in dom or ("%d shapes" % M) not in dom:
        die("the page does not say which job and how many shapes")
    print("%s; marks agree with the vertex maps; %d suspected flips listed, %d outlined"
          % (title.split(" ids=")[0], len(flips), outlined))


if sys.argv[1] == "page":
    page(sys.argv[2], sys.argv[3], sys.argv[4:])
elif sys.argv[1] == "selftest":
    selftest(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]))
else:
    die("usage: view_check.py page|selftest ...")

#!/usr/bin/env bash
# Access with a real mscd: a token file with named tokens and a bare one;
# neither name reaches the other's jobs (status, wait, fetch, vertex map,
# geometry, cancel, delete all answer NOT_FOUND, exactly as for an id that
# does not exist; list shows one's own); a bare token is `default`;
# malformed token files are refused at start with exit 2 naming the line;
# job ids are random and unique over many submits; a store of schema 3
# migrates with its jobs owned by `default`.
. "$(dirname "$0")/mscd_lib.sh"

# 1. malformed token files: exit 2, the line named, nothing created
refused() { # refused NAME CONTENT EXPECTED-MESSAGE
    printf "$2" >"$T/$1.tok"
    chmod 600 "$T/$1.tok"
    timeout 10 "$B/mscd" --listen 127.0.0.1:0 --data-dir "$T/never" \
        --token-file "$T/$1.tok" 2>"$T/$1.err"
    local rc=$?
    [ $rc -eq 2 ] || fail "token file $1: exit $rc, not 2"
    grep -qF "$3" "$T/$1.err" || fail "token file $1: $(cat "$T/$1.err")"
    [ ! -e "$T/never" ] || fail "token file $1: refused start created the data dir"
}
refused dupname 'alice a1\n# comment\nalice a2\n' "$T/dupname.tok:3: the name 'alice' is taken already (line 1)"
refused duptoken 'alice same\n\nbob same\n' "$T/duptoken.tok:3: the same token as line 1"
refused twobare 'first\nsecond\n' "$T/twobare.tok:2: the name 'default' is taken already"
refused words 'alice two words\n' "$T/words.tok:1: expected NAME TOKEN"
refused badname 'ok t1\nal/ice t2\n' "$T/badname.tok:2: the name must be"
refused empty '# no tokens here\n\n' "holds no token"
pass "malformed token files refused with exit 2, naming the line"

# 2. two names and a bare token on one daemon
cat >"$T/mscd.tok" <<'TOK'
# NAME TOKEN, one a line
alice  alice-s3cret
bob    bob-s3cret
old-shared-token
TOK
printf 'alice-s3cret\n' >"$T/alice"
printf 'bob-s3cret\n' >"$T/bob"
printf 'old-shared-token\n' >"$T/old"
chmod 600 "$T"/mscd.tok "$T"/alice "$T"/bob "$T"/old
as() { # as WHO msc-client arguments...
    local who=$1
    shift
    "$B/msc-client" --server "$SERVER" --token-file "$T/$who" "$@"
}
synth "$T/meshes" 3 1000 5
files=("$T"/meshes/*.ply)
start_mscd acc --workers 2 --token-file "$T/mscd.tok"
grep -q "token required (3 names)" "$MSCD_LOG" || fail "start-up line: $(head -1 "$MSCD_LOG")"
# a client given mscd's file (NAME TOKEN lines) says what a client's file holds
"$B/msc-client" --server "$SERVER" --token-file "$T/mscd.tok" ping >/dev/null 2>"$T/sf.err"
[ $? -eq 2 ] || fail "client with mscd's token file: not exit 2"
grep -q "holds its token alone" "$T/sf.err" || fail "client with mscd's token file: $(cat "$T/sf.err")"
ja=$(as alice submit --wait --samples 20 --name hers "${files[@]}" 2>"$T/a.err") ||
    fail "alice's submit: $(cat "$T/a.err")"
jb=$(as bob submit --wait --samples 20 --name his "${files[@]}" 2>"$T/b.err") ||
    fail "bob's submit: $(cat "$T/b.err")"
jd=$(as old submit --samples 20 --name shared "${files[@]}" 2>"$T/d.err") ||
    fail "default's submit: $(cat "$T/d.err")"
as old wait "$jd" >/dev/null 2>&1 || fail "wait on default's job"
grep -q "$ja .* (alice): queued 'hers'" "$MSCD_LOG" || fail "submit not logged with its owner"
grep -q "$jd .* (default): queued 'shared'" "$MSCD_LOG" || fail "a bare token is not default"

# each reaches its own job
as alice status "$ja" >/dev/null || fail "alice: status of her job"
as alice fetch "$ja" -o "$T/a.json" || fail "alice: fetch of her job"
as alice fetch "$ja" --format vertices --pair 0,1 -o "$T/a01.txt" || fail "alice: vertex map"
as bob fetch "$jb" -o "$T/b.json" || fail "bob: fetch of his job"
same_maps "$T/a.json" "$T/b.json" || fail "the same collection, different maps"

# nobody reaches another's: the answer to a job that does not exist, word for word
ghost=jaaaaaaaaaaaaaaaaaaaaaaaaaa
nf() { # nf WHO JOB CMD...: the command fails like for a job that does not exist
    local who=$1 job=$2 rc want got
    shift 2
    as "$who" "$@" "$job" >/dev/null 2>"$T/nf.err"
    rc=$?
    as "$who" "$@" "$ghost" >/dev/null 2>"$T/ghost.err"
    want=$(sed "s/$ghost/JOB/g" "$T/ghost.err")
    got=$(sed "s/$job/JOB/g" "$T/nf.err")
    [ $rc -eq 1 ] || fail "$who $* $job: exit $rc, not 1: $(cat "$T/nf.err")"
    grep -qi "no job" "$T/nf.err" || fail "$who $* $job: not NOT_FOUND: $(cat "$T/nf.err")"
    [ "$got" = "$want" ] || fail "$who $* $job: '$got' differs from the unknown job's '$want'"
}
for pair in "bob $ja" "alice $jb" "old $ja" "alice $jd"; do
    set -- $pair
    nf "$1" "$2" status
    nf "$1" "$2" wait
    nf "$1" "$2" fetch
    nf "$1" "$2" cancel
    nf "$1" "$2" delete
done
as bob fetch "$ja" --format vertices --pair 0,1 -o "$T/vm.txt" 2>"$T/vm.err" &&
    fail "bob fetched alice's vertex map"
grep -qi "no job" "$T/vm.err" || fail "vertex map of another's job: $(cat "$T/vm.err")"
as bob view "$ja" -o "$T/v.html" 2>"$T/view.err" && fail "bob viewed alice's job"
grep -qi "no job" "$T/view.err" || fail "view of another's job: $(cat "$T/view.err")"
# the raw protocol too, for vertex maps and geometry (the client stops at fetch)
python3 - "$(dirname "$0")" "$SERVER" bob-s3cret "$ja" "$ghost" >"$T/wire.out" <<'PY' ||
import sys
sys.path.insert(0, sys.argv[1])
import mscd_wire
from mscd_wire import Conn, hello, request, field_bytes, field_varint, check, NOT_FOUND, OK
addr, token, job, ghost = sys.argv[2:6]
c = Conn(addr)
r = c.call(hello(token=token))
check(r is not None and r[0] == OK, "hello as bob")
bodies = {"status": (6, b""), "fetch": (7, b""), "cancel": (8, b""),
          "vertex map": (11, field_varint(2, 0) + field_varint(3, 1)),
          "geometry": (12, field_varint(2, 0)), "delete": (13, b"")}
for what, (num, rest) in bodies.items():
    a = c.call(request(num, field_bytes(1, job) + rest))
    b = c.call(request(num, field_bytes(1, ghost) + rest))
    check(a is not None and a[0] == NOT_FOUND, "%s of another's job -> %r" % (what, a))
    check(a is not None and b is not None and
          a[1].replace(job, "JOB") == b[1].replace(ghost, "JOB"),
          "%s: the same answer as for an unknown job (%r, %r)" % (what, a, b))
sys.exit(1 if mscd_wire.failures else 0)
PY
    fail "raw requests for another's job: $(grep FAIL "$T/wire.out")"

# list: one's own jobs only
as alice list >"$T/la" || fail "alice: list"
as bob list >"$T/lb" || fail "bob: list"
as old list >"$T/ld" || fail "default: list"
grep -q "$ja" "$T/la" && ! grep -q "$jb" "$T/la" && ! grep -q "$jd" "$T/la" ||
    fail "alice's list: $(cat "$T/la")"
grep -q "$jb" "$T/lb" && ! grep -q "$ja" "$T/lb" || fail "bob's list: $(cat "$T/lb")"
[ "$(awk 'NR > 1' "$T/ld" | wc -l)" -eq 1 ] && grep -q "$jd" "$T/ld" ||
    fail "default's list: $(cat "$T/ld")"

# the owner still can: cancel answers, delete removes
as alice status "$ja" >/dev/null || fail "alice's job touched by the others"
as alice delete "$ja" >/dev/null || fail "alice: delete of her job"
nf alice "$ja" status
as bob status "$jb" >/dev/null || fail "bob's job went with alice's"
pass "two names and a bare token: each sees only its own jobs, others get NOT_FOUND"

# 2c. Fair share: while alice's long job runs she queues two more, then bob
#     one; bob's runs next (round robin by owner), hers after it, in order.
long=$(as alice submit --samples 500 --name long "${files[@]}") || fail "alice's long job"
queue=()
for n in a2 a3; do
    queue+=("$(as alice submit --samples 20 --name "$n" "${files[@]}")") || fail "alice's $n"
done
queue+=("$(as bob submit --samples 20 --name b1 "${files[@]}")") || fail "bob's b1"
for j in "$long" "${queue[@]:0:2}"; do
    as alice wait "$j" >/dev/null 2>"$T/wait.err" || fail "alice's $j: $(cat "$T/wait.err")"
done
as bob wait "${queue[2]}" >/dev/null 2>"$T/wait.err" || fail "bob's job: $(cat "$T/wait.err")"
PYTHONPATH="$B/python" /usr/bin/python3 - "$SERVER" "$T/alice" "$T/bob" "$long" "${queue[@]}" <<'PY' ||
import sys
import msc
server, alice, bob, long, a2, a3, b1 = sys.argv[1:]
with msc.Client(server, token_file=alice) as c:
    L, A2, A3 = (c.status(j) for j in (long, a2, a3))
with msc.Client(server, token_file=bob) as c:
    B1 = c.status(b1)
# what is tested needs all three queued while the long job ran
assert B1.submitted_at < L.finished_at, "the long job ended before bob's was queued"
order = sorted([("a2", A2.started_at), ("a3", A3.started_at), ("b1", B1.started_at)],
               key=lambda x: x[1])
assert [n for n, _ in order] == ["b1", "a2", "a3"], "started in the order %s" % order
PY
    fail "fair share between owners"
pass "fair share: bob's job ran before alice's two queued earlier, hers in their order"

# 2b. A digest is no capability: carol knows the digests of meshes alice
#     uploaded (alice.ply, ...), but to her they are missing, a submit over
#     them is refused as for digests nobody uploaded, and once she uploads
#     them herself her job's shapes carry her names, not alice's.
synth "$T/hers" 3 1000 6
for i in 0 1 2; do cp "$T/hers/shape_00$i.ply" "$T/hers/alice$i.ply"; done
as alice submit --wait --samples 20 "$T"/hers/alice*.ply >/dev/null 2>"$T/a2.err" ||
    fail "alice's second submit: $(cat "$T/a2.err")"
printf 'carol-s3cret\n' >"$T/carol"
chmod 600 "$T/carol"
printf 'carol carol-s3cret\n' >>"$T/mscd.tok"
stop_mscd
start_mscd acc --workers 2 --token-file "$T/mscd.tok"
PYTHONPATH="$B/python" /usr/bin/python3 - "$SERVER" "$T/carol" "$T"/hers/alice*.ply <<'PY' ||
import hashlib, sys
import msc
from msc import msc_pb2 as pb
server, token, files = sys.argv[1], sys.argv[2], sys.argv[3:]
digests = [hashlib.sha256(open(f, "rb").read()).digest() for f in files]
unknown = [hashlib.sha256(b"nobody uploaded this %d" % i).digest() for i in range(3)]
c = msc.Client(server, token_file=token)
if c.missing(digests) != set(digests):
    sys.exit("alice's meshes are not missing to carol")
def refusal(ds):
    try:
        c._call("submit", pb.SubmitRequest(sha256=ds))
    except msc.NotFound as e:
        return str(e).replace(ds[0].hex(), "DIGEST")
    sys.exit("a submit over %s was not refused" % ("alice's digests" if ds is digests else "unknown ones"))
got, want = refusal(digests), refusal(unknown)
if got != want:
    sys.exit("carol's submit over alice's digests: '%s', not as for unknown ones: '%s'" % (got, want))
print(got)
PY
    fail "a digest gave carol alice's meshes"
for i in 0 1 2; do cp "$T/hers/alice$i.ply" "$T/hers/carol$i.ply"; done
jc=$(as carol submit --wait --samples 20 "$T"/hers/carol*.ply 2>"$T/c.err") ||
    fail "carol's submit of her own copies: $(cat "$T/c.err")"
grep -c "uploaded" "$T/c.err" | grep -qx 3 || fail "carol uploaded not 3 meshes: $(cat "$T/c.err")"
as carol fetch "$jc" -o "$T/c.json" || fail "carol: fetch"
names=$(job_field "$T/c.json" '",".join(s["name"] for s in r["shapes"])')
[ "$names" = "carol0.ply,carol1.ply,carol2.ply" ] || fail "carol's job names her shapes '$names'"
stop_mscd
pass "a digest is no capability: another's meshes are missing to carol, refused as unknown, and her copies carry her names"

# 3. random ids, unique over many submits, the same after a restart
start_mscd acc --workers 1 --token-file "$T/mscd.tok"
: >"$T/ids"
for i in $(seq 30); do
    id=$(as alice submit --samples 20 "${files[@]}" 2>>"$T/many.err") || fail "submit $i: $(tail -3 "$T/many.err")"
    echo "$id" >>"$T/ids"
    as alice cancel "$id" >/dev/null 2>&1 || fail "cancel $id"
done
grep -Evq '^j[a-z2-7]{26}$' "$T/ids" && fail "ids not j + 26 base32: $(grep -Ev '^j[a-z2-7]{26}$' "$T/ids" | head -3)"
[ "$(sort -u "$T/ids" | wc -l)" -eq 30 ] || fail "ids repeat: $(sort "$T/ids" | uniq -d)"
# neither a counter nor a shared prefix: the ids of consecutive submits
# differ in most of their 26 characters
python3 - "$T/ids" <<'PY' || fail "ids look sequential"
import sys
ids = open(sys.argv[1]).read().split()
same = min(sum(a == b for a, b in zip(x, y)) for x, y in zip(ids, ids[1:]))
worst = max(sum(a == b for a, b in zip(x[1:], y[1:])) for x, y in zip(ids, ids[1:]))
sys.exit(0 if worst <= 10 else "consecutive ids share %d characters" % worst)
PY
stop_mscd
pass "job ids random (j + 26 base32 characters), 30 distinct"

# 4. a store of schema 3 (before owners): its jobs, sequential ids and all,
#    belong to default
start_mscd v3
stop_mscd
sqlite3 "$T/v3/mscd.db" <<'SQL' || fail "sqlite3"
DROP INDEX jobs_by_owner;
ALTER TABLE jobs DROP COLUMN owner;
ALTER TABLE jobs DROP COLUMN error_code;
ALTER TABLE meshes DROP COLUMN shared_edges;
ALTER TABLE meshes DROP COLUMN isolated_vertices;
ALTER TABLE meshes DROP COLUMN duplicate_faces;
INSERT INTO jobs(id, name, state, n_ext, n_samples, keep, method, geodesic, shapes,
                 submitted, finished, error)
    VALUES ('j000001', 'from v3', 4, 6, 50, 16, 0, 0, 2, 100.0, 101.0, 'cancelled before it started');
PRAGMA user_version=3;
SQL
[ "$(sqlite3 "$T/v3/mscd.db" 'PRAGMA user_version')" = 3 ] || fail "not a v3 store"
start_mscd v3 --token-file "$T/mscd.tok"
[ "$(sqlite3 "$T/v3/mscd.db" 'PRAGMA user_version')" = 7 ] || fail "store not migrated to 7"
as old status j000001 >"$T/old.st" || fail "default: status of the old job"
grep -q "cancelled" "$T/old.st" || fail "old job's status: $(cat "$T/old.st")"
as old list | grep -q "j000001" || fail "default's list lacks the old job"
nf alice j000001 status
as old delete j000001 >/dev/null || fail "default: delete of the old job"
stop_mscd
start_mscd v3   # an open daemon: everybody is default
client list >"$T/open.list" || fail "open daemon: list"
[ "$(awk 'NR > 1' "$T/open.list" | wc -l)" -eq 0 ] || fail "deleted old job listed: $(cat "$T/open.list")"
stop_mscd
pass "schema 3 store migrated, its jobs owned by default"

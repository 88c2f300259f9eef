#!/usr/bin/env bash
# msc-client's output paths (-o) against what is not a regular file, with a
# real daemon: a character device (made with mknod in the scratch dir, so
# the machine's /dev/null is never the target) and a FIFO are written in
# place and are still the device and the FIFO afterwards; '-' is standard
# output; a regular file is replaced atomically (a new inode), and through
# a symlink it is the target that is replaced, the link staying a link,
# even when it dangles.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/in" 2 1500 71
start_mscd data
job=$(client submit --wait "$T"/in/*.ply 2>/dev/null) || fail "submit"
client fetch "$job" -o "$T/ref.json" || fail "fetch to a new file"
[ -f "$T/ref.json" ] && [ -s "$T/ref.json" ] || fail "fetch wrote no file"

# a FIFO: written in place, a reader gets the whole result
mkfifo "$T/fifo"
timeout 60 cat "$T/fifo" >"$T/fifo.out" &
reader=$!
timeout 60 "$B/msc-client" --server "$SERVER" fetch "$job" -o "$T/fifo" ||
    fail "fetch to a FIFO"
wait "$reader"
[ -p "$T/fifo" ] || fail "the FIFO is no longer a FIFO: $(ls -l "$T/fifo")"
cmp -s "$T/fifo.out" "$T/ref.json" || fail "the FIFO's reader got another result"
pass "a FIFO is written in place and stays a FIFO"

# a character device: a null device of our own (major 1, minor 3)
if mknod "$T/null" c 1 3 2>"$T/mknod.err"; then
    client fetch "$job" -o "$T/null" || fail "fetch to a character device"
    client fetch "$job" --format vertices --pair 0,1 -o "$T/null" ||
        fail "a vertex map to a character device"
    client view "$job" -o "$T/null" || fail "view to a character device"
    [ -c "$T/null" ] || fail "the device is no longer a device: $(ls -l "$T/null")"
    [ "$(stat -c '%t,%T' "$T/null")" = "1,3" ] ||
        fail "the device changed: $(stat -c '%t,%T' "$T/null")"
    ! ls "$T"/null.tmp.* >/dev/null 2>&1 || fail "a temporary was left beside the device"
    pass "a character device is written in place and stays the device it was"
elif [ "$(id -u)" -eq 0 ]; then
    fail "mknod failed as root: $(cat "$T/mknod.err")"
else
    echo "note: not root, no device node to test against (the FIFO covers writing in place)"
fi

# '-': standard output, and no file named '-'
(cd "$T" && "$B/msc-client" --server "$SERVER" fetch "$job" -o - >"$T/stdout.json") ||
    fail "fetch -o -"
cmp -s "$T/stdout.json" "$T/ref.json" || fail "-o - wrote something else to stdout"
[ ! -e "$T/-" ] || fail "-o - made a file named '-'"
pass "-o - is standard output"

# a regular file: replaced (new inode), not rewritten in place
before=$(stat -c %i "$T/ref.json")
client fetch "$job" -o "$T/ref.json" || fail "fetch over a file"
[ "$(stat -c %i "$T/ref.json")" != "$before" ] || fail "the file was rewritten in place, not replaced"
pass "a regular file is replaced atomically"

# symlinks: the target is replaced, the link stays
echo old >"$T/target.json"
ln -s target.json "$T/link.json"
client fetch "$job" -o "$T/link.json" || fail "fetch through a symlink"
[ -L "$T/link.json" ] || fail "the symlink was replaced by a file"
cmp -s "$T/target.json" "$T/ref.json" || fail "the symlink's target did not get the result"
mkdir "$T/sub"
ln -s ../new.json "$T/sub/dangling.json"
client fetch "$job" -o "$T/sub/dangling.json" || fail "fetch through a dangling symlink"
[ -L "$T/sub/dangling.json" ] || fail "the dangling symlink was replaced by a file"
cmp -s "$T/new.json" "$T/ref.json" || fail "the dangling symlink's target was not made"
ln -s loop.json "$T/loop.json"
client fetch "$job" -o "$T/loop.json" 2>"$T/loop.err" && fail "a symlink loop was written"
grep -q "cannot write $T/loop.json" "$T/loop.err" || fail "a symlink loop said: $(cat "$T/loop.err")"
pass "through a symlink its target is replaced, the link stays; a loop is an error"

[ -c /dev/null ] || fail "/dev/null is no longer a device"

#!/usr/bin/env bash
# Runs the over-vcan HIL tests in a VM, because the CI kernel has no SocketCAN
# (see shared/spec/platform-notes.md): a Debian kernel with the CAN modules boots under QEMU
# (TCG, never KVM), the host root is shared read-only over 9p, the guest creates vcan0 and runs
# the host-built test binary with CI=true plus a `candump` of the bus beside it, and prints a
# sentinel line that this script parses. Exit status: 0 only if the tests passed.
#
# On a Linux machine that has vcan, run the same tests directly instead:
#   sudo modprobe vcan; sudo ip link add dev vcan0 type vcan; sudo ip link set up vcan0
#   CI=true cargo test -p hil-tests --test vcan
#
# Environment: VCAN_VM_TIMEOUT (seconds, default 900), VCAN_TEST_FILTER (test name filter),
# VCAN_VM_CPUS (vCPUs, default 2).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
HERE="$ROOT/scripts/vcan"
CACHE="$ROOT/target/vcan-vm"
TIMEOUT="${VCAN_VM_TIMEOUT:-900}"
FILTER="${VCAN_TEST_FILTER:-}"
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi

log() { echo "vcan-hil: $*" >&2; }

# 1. Host packages (QEMU, busybox for the initramfs, kmod for dependency resolution, iproute2
#    and can-utils used inside the guest from the shared host root).
need=()
command -v qemu-system-x86_64 >/dev/null || need+=(qemu-system-x86)
[ -x /bin/busybox ] || need+=(busybox-static)
command -v cpio >/dev/null || need+=(cpio)
command -v modprobe >/dev/null || need+=(kmod)
command -v ip >/dev/null || need+=(iproute2)
command -v candump >/dev/null || need+=(can-utils)
if [ "${#need[@]}" -gt 0 ]; then
    log "installing ${need[*]}"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi

# 2. The Debian kernel that has CAN as modules (unpacked, never installed over the host).
KPKG="$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*\)$/\1/p' | head -n1)"
[ -n "$KPKG" ] || { log "cannot resolve the kernel package of linux-image-amd64"; exit 1; }
KVER="${KPKG#linux-image-}"
KDIR="$CACHE/$KVER"
if [ ! -f "$KDIR/root/boot/vmlinuz-$KVER" ]; then
    log "fetching $KPKG"
    mkdir -p "$KDIR/deb"
    (cd "$KDIR/deb" && rm -f ./*.deb && apt-get download "$KPKG" >&2)
    rm -rf "$KDIR/root"
    dpkg -x "$KDIR"/deb/*.deb "$KDIR/root"
fi
# The package's postinst would run depmod; it was not installed, so run it on the unpacked tree.
[ -f "$KDIR/root/lib/modules/$KVER/modules.dep" ] || depmod -b "$KDIR/root" "$KVER"

# 3. The initramfs: busybox and the modules, in dependency order.
INITRD="$KDIR/initrd.gz"
if [ ! -f "$INITRD" ] || [ "$HERE/init" -nt "$INITRD" ] || [ "${BASH_SOURCE[0]}" -nt "$INITRD" ]; then
    log "building the initramfs"
    IR="$KDIR/initramfs"
    rm -rf "$IR"
    mkdir -p "$IR"/{bin,dev,proc,sys,mnt,modules}
    cp /bin/busybox "$IR/bin/busybox"
    for a in sh mount umount insmod mkdir chroot poweroff sleep cat echo mknod; do
        ln -s busybox "$IR/bin/$a"
    done
    : >"$IR/modules/order"
    n=0
    modprobe -d "$KDIR/root" -S "$KVER" -a --show-depends vcan can-raw 9p 9pnet_virtio virtio_pci \
        | awk '$1 == "insmod" && !seen[$2]++ { print $2 }' | while read -r ko; do
        n=$((n + 1))
        name="$(printf '%02d' "$n")-$(basename "$ko")"
        case "$ko" in
            *.xz) xz -dc "$ko" >"$IR/modules/${name%.xz}"; name="${name%.xz}" ;;
            *.zst) zstd -qdc "$ko" >"$IR/modules/${name%.zst}"; name="${name%.zst}" ;;
            *) cp "$ko" "$IR/modules/$name" ;;
        esac
        echo "$name" >>"$IR/modules/order"
    done
    [ -s "$IR/modules/order" ] || { log "no modules resolved"; exit 1; }
    install -m 0755 "$HERE/init" "$IR/init"
    (cd "$IR" && find . | cpio -o -H newc --quiet | gzip -1) >"$INITRD"
fi

# 4. The test binary, built on the host (normal target dir, shared with the guest over 9p).
log "building the vcan HIL tests"
TEST_BIN="$(cargo test -p hil-tests --test vcan --no-run --message-format=json 2>/dev/null \
    | grep -o '"executable":"[^"]*"' | tail -n1 | sed 's/"executable":"\(.*\)"/\1/' || true)"
[ -n "$TEST_BIN" ] && [ -x "$TEST_BIN" ] || { log "could not build the vcan test binary"; cargo test -p hil-tests --test vcan --no-run; exit 1; }

# 5. What the guest runs (inside the chroot of the host root).
RUN="$CACHE/guest-run.sh"
cat >"$RUN" <<GUEST
#!/bin/sh
cd "$ROOT"
export CI=true HOME=/run/hil TMPDIR=/run/hil RUST_BACKTRACE=1 PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
mkdir -p /run/hil
ip link add dev vcan0 type vcan && ip link set up vcan0 || { echo "VCAN-HIL-RESULT: rc=97 (cannot create vcan0)"; exit 0; }
candump -L any >/run/hil/candump.log 2>/run/hil/candump.err &
CANDUMP=\$!
"$TEST_BIN" --test-threads=1 --nocapture $FILTER
RC=\$?
sleep 0.2
kill \$CANDUMP 2>/dev/null
wait \$CANDUMP 2>/dev/null
echo "candump (a third-party client on the same bus) saw \$(wc -l </run/hil/candump.log) frames; first lines:"
head -n 5 /run/hil/candump.log
echo "VCAN-HIL-RESULT: rc=\$RC"
GUEST
chmod 0755 "$RUN"

# 6. Boot (TCG) with a timeout; the console is the result channel.
CONSOLE="$CACHE/console.log"
log "booting $KVER under QEMU (TCG, timeout ${TIMEOUT}s)"
set +e
# Two vCPUs by default (VCAN_VM_CPUS): the plant and the two agent processes then run in
# parallel and vcan's delivery order between senders is not their send order — the plant's
# sensor frame of tick k can reach an agent before its peer's frames of tick k−1. The agent hosts
# wait for those (hal-sim AgentHost::wait_peer), so the digest must still match the in-process
# run here; VCAN_VM_CPUS=1 serialises everything.
timeout --kill-after=10 "$TIMEOUT" qemu-system-x86_64 -accel tcg -m 1024 -smp "${VCAN_VM_CPUS:-2}" -nographic -no-reboot \
    -kernel "$KDIR/root/boot/vmlinuz-$KVER" -initrd "$INITRD" \
    -append "console=ttyS0 quiet panic=-1 hil_run=$RUN" \
    -fsdev local,id=h,path=/,security_model=none,readonly=on,multidevs=remap \
    -device virtio-9p-pci,fsdev=h,mount_tag=hostroot </dev/null 2>&1 | tee "$CONSOLE"
QRC=${PIPESTATUS[0]}
set -e
if [ "$QRC" = 124 ] || [ "$QRC" = 137 ]; then
    log "FAILED: the VM timed out after ${TIMEOUT}s"
    exit 1
fi
RES="$(tr -d '\r' <"$CONSOLE" | sed -n 's/^VCAN-HIL-RESULT: rc=\([0-9]*\).*/\1/p' | tail -n1)"
if [ -z "$RES" ]; then
    log "FAILED: no result line from the guest (qemu exit $QRC)"
    exit 1
fi
if [ "$RES" != 0 ]; then
    log "FAILED: the vcan HIL tests failed in the VM (rc=$RES)"
    exit 1
fi
log "ok: vcan HIL tests passed in the VM"

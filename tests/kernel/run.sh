#!/usr/bin/env bash
# Kernel HIL: runs tests/kernel's tests (the SocketCAN and libgpiod backends against vcan0
# and a gpio-sim chip) inside a qemu VM on Debian 12's own kernel, because the machines we build
# on have neither CAN nor GPIO. Usage: tests/kernel/run.sh BUILD_DIR [gtest arguments...]
#
# The kernel pieces come from Debian's archive at run time (never committed, never hard-coded):
# the kernel that linux-image-amd64 depends on now, its headers, and the gpio-sim and irq_sim
# sources of the same version from linux-source, from which gpio-sim.ko is built out of tree
# (Debian's kernel lacks CONFIG_GPIO_SIM). What that yields (vmlinux, the modules, an initramfs)
# is cached per kernel version in $YAWSCAN_KERNEL_CACHE (default /var/cache/yawscan/kernel).
# The VM boots under TCG (no usable KVM here) with the host's root read-only over 9p and
# BUILD_DIR read-write, and runs BUILD_DIR/tests/kernel/kernel_hil_tests; see docs/testing.md.
# Exit status: that of the tests (0 pass, 1 fail); 2 when the VM itself failed; 0 with
# "SKIPPED" only where qemu cannot run at all.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: run.sh BUILD_DIR [gtest arguments]}" && pwd)
shift
timeout_s=${YAWSCAN_KERNEL_HIL_TIMEOUT:-900}

say() { printf 'kernel-hil: %s\n' "$*" >&2; }

if ! command -v qemu-system-x86_64 >/dev/null; then
  say "SKIPPED: qemu-system-x86_64 is not installed (tools/setup.sh installs qemu-system-x86)"
  exit 0
fi
if ! qemu-system-x86_64 -version >/dev/null 2>&1; then
  say "SKIPPED: qemu-system-x86_64 cannot run on this machine"
  exit 0
fi

# 1. The current kernel of Debian 12, resolved through the metapackage.
resolve() { apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}'; }
kpkg=$(resolve)
if [ -z "$kpkg" ]; then
  apt-get update -qq >/dev/null 2>&1 || true  # no package lists yet
  kpkg=$(resolve)
fi
[ -n "$kpkg" ] || { say "cannot resolve linux-image-amd64 (apt-get update?)"; exit 2; }
kver=${kpkg#linux-image-}
debver=$(apt-cache policy "$kpkg" | awk '/Candidate:/{print $2}')
cache=${YAWSCAN_KERNEL_CACHE:-/var/cache/yawscan/kernel}/$kver
say "kernel $kver ($debver), cache $cache"

if [ ! -s "$cache/vmlinux" ] || [ ! -s "$cache/initramfs.cpio.gz" ] ||
   [ "$cache/initramfs.cpio.gz" -ot "$here/init" ]; then
  scratch=$(mktemp -d /var/tmp/yawscan-kernel.XXXXXX)
  trap 'rm -rf "$scratch"' EXIT
  cd "$scratch"
  srcpkg=linux-source-$(echo "$kver" | cut -d. -f1,2)
  hdrdeps=$(apt-cache depends "linux-headers-$kver" | awk '/Depends: linux-(headers|kbuild)-/{print $2}')
  mkdir dl
  # shellcheck disable=SC2086  # one word per package
  (cd dl && apt-get download -q "$kpkg" "linux-headers-$kver" $hdrdeps "$srcpkg=$debver" 2>&1 |
     grep -v -i unsandboxed || true)
  ls dl/"${kpkg}"_*.deb dl/"${srcpkg}"_*.deb >/dev/null || { say "download failed"; exit 2; }

  # 2. The kernel and its modules, unpacked (not installed), and the uncompressed vmlinux (its
  #    PVH entry boots 3-4 s faster under TCG than the xz-compressed bzImage).
  dpkg-deb -x dl/"${kpkg}"_*.deb kroot
  depmod -b "$scratch/kroot" "$kver"
  vmlinuz=kroot/boot/vmlinuz-$kver
  offset=$(LC_ALL=C grep -obUaP '\xFD7zXZ\x00' "$vmlinuz" | awk -F: 'NR == 1 {print $1}')
  [ -n "$offset" ] || { say "no xz stream in $vmlinuz"; exit 2; }
  tail -c +$((offset + 1)) "$vmlinuz" | xz -dc > vmlinux 2>/dev/null || true
  [ "$(head -c 4 vmlinux | od -An -c | tr -d ' ')" = "177ELF" ] || { say "no ELF vmlinux in $vmlinuz"; exit 2; }

  # 3. Headers; their arch Makefile includes the -common tree by absolute path.
  for d in dl/linux-headers-*.deb dl/linux-kbuild-*.deb; do dpkg-deb -x "$d" hdr; done
  sed -i "s#^include /usr/src/#include $scratch/hdr/usr/src/#" "hdr/usr/src/linux-headers-$kver/Makefile"

  # 4. gpio-sim out of tree, with irq_sim.c linked in (CONFIG_IRQ_SIM is off in Debian) and
  #    generic_handle_irq() for the unexported irq_to_desc().
  mkdir mod
  dpkg-deb --fsys-tarfile dl/"${srcpkg}"_*.deb | tar -xO "./usr/src/$srcpkg.tar.xz" |
    tar -xJ --strip-components=1 -C mod "$srcpkg/drivers/gpio/gpio-sim.c" \
      "$srcpkg/drivers/gpio/gpiolib.h" "$srcpkg/kernel/irq/irq_sim.c"
  mv mod/drivers/gpio/gpio-sim.c mod/gpio-sim-core.c
  mv mod/drivers/gpio/gpiolib.h mod/kernel/irq/irq_sim.c mod/
  sed -i 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_irq(irqnum);/' mod/irq_sim.c
  grep -q 'generic_handle_irq(irqnum);' mod/irq_sim.c || { say "irq_sim.c changed: patch no longer applies"; exit 2; }
  printf 'obj-m := gpio-sim.o\ngpio-sim-y := gpio-sim-core.o irq_sim.o\n' > mod/Kbuild
  make -s -C "hdr/usr/src/linux-headers-$kver" M="$scratch/mod" modules > mod/build.log 2>&1 ||
    { tail -30 mod/build.log; say "gpio-sim.ko did not build"; exit 2; }
  strip --strip-debug mod/gpio-sim.ko

  # 5. The initramfs: static busybox, the modules in dependency order, /init.
  mkdir -p ird/bin ird/modules ird/proc ird/sys ird/dev ird/tmp ird/mnt
  cp /bin/busybox ird/bin/busybox
  cp "$here/init" ird/init
  chmod 755 ird/init
  : > ird/modules/order
  for m in vcan can-raw configfs 9p 9pnet_virtio virtio_pci; do
    modprobe -d "$scratch/kroot" -S "$kver" --show-depends "$m" | awk '$1 == "insmod" {print $2}'
  done | awk '!seen[$0]++' | while read -r ko; do
    cp "$ko" ird/modules/ && basename "$ko" >> ird/modules/order
  done
  cp mod/gpio-sim.ko ird/modules/ && echo gpio-sim.ko >> ird/modules/order
  (cd ird && find . | cpio -o -H newc --quiet | gzip -1) > initramfs.cpio.gz

  # Into the cache whole or not at all: a run killed half-way leaves nothing half-written.
  mkdir -p "$(dirname "$cache")"
  fresh=$(mktemp -d "$cache.new.XXXXXX")
  cp vmlinux initramfs.cpio.gz "$fresh/"
  cp ird/modules/order "$fresh/modules.order"
  rm -rf "$cache"
  mv "$fresh" "$cache"
  cd "$build"
  rm -rf "$scratch"
  trap - EXIT
  say "built and cached: $(tr '\n' ' ' < "$cache/modules.order")"
fi

# 6. What the VM runs, chrooted into the host's root, in the build directory: the kernel tests'
#    binary (gtest arguments passed on), its XML report left in BUILD_DIR/kernel-hil/.
tests=$build/tests/kernel/kernel_hil_tests
[ -x "$tests" ] || { say "no $tests: build it first (cmake --build $build)"; exit 2; }
mkdir -p "$build/kernel-hil"
rm -f "$build/kernel-hil/results.xml" "$build/kernel-hil/tests.log"
{
  echo "cd '$build' || exit 97"
  printf "'%s' --gtest_output=xml:kernel-hil/results.xml" "$tests"
  for a in "$@"; do printf " '%s'" "$a"; done
  echo ' 2>&1 | tee kernel-hil/tests.log'
  echo 'exit ${PIPESTATUS[0]}'
} > "$build/kernel-hil/run.sh"

# 7. Boot under TCG with a hard timeout.
set +e
timeout --kill-after=10 "$timeout_s" qemu-system-x86_64 -accel tcg -m 1536 -nographic -no-reboot \
  -nic none -kernel "$cache/vmlinux" -initrd "$cache/initramfs.cpio.gz" \
  -append "console=ttyS0 panic=-1 quiet hil.work=$build" \
  -device isa-debug-exit,iobase=0xf4,iosize=4 \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap,id=hostroot \
  -virtfs "local,path=$build,mount_tag=work,security_model=none,id=work" \
  </dev/null > "$build/kernel-hil/console.log" 2>&1
qemu_rc=$?
set -e
cat "$build/kernel-hil/console.log"
marker=$(grep -aoE 'HIL-RESULT: (PASS|FAIL) \([0-9]+\)' "$build/kernel-hil/console.log" | tail -1 || true)
case "$qemu_rc:$marker" in
  "33:HIL-RESULT: PASS (0)") say "PASS"; exit 0 ;;
  35:HIL-RESULT:\ FAIL*) say "FAIL: $marker"; exit 1 ;;
  124:* | 137:*) say "the VM did not finish within ${timeout_s} s"; exit 2 ;;
  *) say "the VM failed (qemu exit $qemu_rc, marker '${marker:-none}')"; exit 2 ;;
esac

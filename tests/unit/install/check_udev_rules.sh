#!/bin/sh
# check_udev_rules.sh RULES: loads RULES (alone) into `udevadm test` inside a private mount namespace against a
# fake sysfs of USB-serial adapters; fails on any diagnostic udev prints about the file, then checks what the
# rules do. Exit 77 = skipped (no udevadm, or no mount namespace). Needs root.
#   GRASPD_GLOVE_SERIAL / GRASPD_EXO_SERIAL / GRASPD_EXO_USB: the values the rules were filled with.
#   --expect-diagnostics: succeed only if udev complains (the self-test that this check can fail).
set -eu
expect_diag=0
if [ "${1-}" = --expect-diagnostics ]; then expect_diag=1; shift; fi
rules=$(readlink -f "$1")
glove_serial=${GRASPD_GLOVE_SERIAL:-FTGLOVE1}
exo_serial=${GRASPD_EXO_SERIAL:-A9EXO42}
exo_usb=${GRASPD_EXO_USB:-0403:6001}

if [ "${GRASPD_IN_NAMESPACE-}" != 1 ]; then
  command -v udevadm >/dev/null || { echo "SKIP: udevadm is not installed (Debian's udev package)"; exit 77; }
  [ "$(id -u)" = 0 ] || { echo "SKIP: needs root for a mount namespace"; exit 77; }
  unshare -m true 2>/dev/null || { echo "SKIP: cannot make a mount namespace here"; exit 77; }
  if [ $expect_diag = 1 ]; then set -- --expect-diagnostics "$rules"; else set -- "$rules"; fi
  GRASPD_IN_NAMESPACE=1 exec unshare -m --propagation private sh "$0" "$@"
fi

# --- inside the namespace: nothing below touches the host's /dev, /run, /sys, /etc ---
work=$(mktemp -d)
mkdir "$work/realdev"
mount --bind /dev "$work/realdev"
mount -t tmpfs graspd-dev /dev
for n in null zero urandom random; do touch "/dev/$n"; mount --bind "$work/realdev/$n" "/dev/$n"; done
mount -t tmpfs graspd-run /run
for d in /etc/udev/rules.d /usr/lib/udev/rules.d /lib/udev/rules.d /usr/local/lib/udev/rules.d; do
  [ -d "$d" ] && mount -t tmpfs graspd-rules "$d"
done
mkdir -p /run/udev/rules.d
cp "$rules" /etc/udev/rules.d/99-graspd.rules
cp /etc/group "$work/group"
grep -q '^graspd:' "$work/group" || echo "graspd:x:64991:" >> "$work/group"
mount --bind "$work/group" /etc/group
gid=$(getent group graspd | cut -d: -f3)

mount -t tmpfs graspd-sys /sys
mkdir -p /sys/bus/usb /sys/bus/usb-serial /sys/class/tty
# usb_serial_adapter PORT VID PID SERIAL TTY MINOR: an FTDI-like adapter at usb1/PORT with its tty.
usb_serial_adapter() {
  u=/sys/devices/pci0000:00/0000:00:14.0/usb1/$1
  mkdir -p "$u/$1:1.0/$5/tty/$5"
  printf 'MAJOR=189\nMINOR=%s\nDEVNAME=bus/usb/001/%03d\nDEVTYPE=usb_device\n' "$6" "$6" > "$u/uevent"
  echo "$2" > "$u/idVendor"; echo "$3" > "$u/idProduct"; echo "$4" > "$u/serial"
  ln -s ../../../../bus/usb "$u/subsystem"
  printf 'DEVTYPE=usb_interface\n' > "$u/$1:1.0/uevent"
  ln -s ../../../../../bus/usb "$u/$1:1.0/subsystem"
  : > "$u/$1:1.0/$5/uevent"
  ln -s ../../../../../../bus/usb-serial "$u/$1:1.0/$5/subsystem"
  printf 'MAJOR=188\nMINOR=%s\nDEVNAME=%s\n' "$6" "$5" > "$u/$1:1.0/$5/tty/$5/uevent"
  ln -s ../../../../../../../../class/tty "$u/$1:1.0/$5/tty/$5/subsystem"
}
usb_serial_adapter 1-1 0403 6001 "$glove_serial" ttyUSB0 0
usb_serial_adapter 1-2 "${exo_usb%:*}" "${exo_usb#*:}" "$exo_serial" ttyUSB1 1
usb_serial_adapter 1-3 0403 6001 FTOTHER99 ttyUSB2 2     # an unrelated FTDI cable

run() {  # run NAME SYSPATH: udevadm test output in $work/NAME
  SYSTEMD_DEVICE_VERIFY_SYSFS=0 SYSTEMD_LOG_LEVEL=debug udevadm test --action=add "$2" > "$work/$1" 2>&1 || true
}
base=/sys/devices/pci0000:00/0000:00:14.0/usb1
run glove "$base/1-1/1-1:1.0/ttyUSB0/tty/ttyUSB0"
run glove_usb "$base/1-1"
run exo "$base/1-2/1-2:1.0/ttyUSB1/tty/ttyUSB1"
run other "$base/1-3/1-3:1.0/ttyUSB2/tty/ttyUSB2"
run other_usb "$base/1-3"

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# 1. Diagnostics: udev reports rule problems as "FILE:LINE message" while loading (unknown key, bad operator,
#    unknown group/user, invalid value). A line naming the file that is not a device's trace of an applied
#    token ("ttyUSB0: FILE:LINE GROUP 64991") is one.
grep -h "99-graspd.rules" "$work/glove" | grep -v '^[A-Za-z0-9_.:-]*: /etc/udev/rules.d/99-graspd.rules:[0-9]* ' \
  | grep -v '^Reading rules file: ' > "$work/diagnostics" || true
grep -q '^Reading rules file: /etc/udev/rules.d/99-graspd.rules' "$work/glove" || fail "udevadm did not read the rules"
if [ $expect_diag = 1 ]; then
  if [ -s "$work/diagnostics" ]; then echo "udev's diagnostics (expected):"; cat "$work/diagnostics"; exit 0; fi
  echo "FAIL: udev printed no diagnostic for a broken file"; exit 1
fi
if [ -s "$work/diagnostics" ]; then fail "udev's diagnostics about the rules:"; cat "$work/diagnostics"; fi

has() { grep -q -- "$2" "$work/$1" || { fail "$1: no '$2'"; sed -n '/^DEVPATH=/,$p' "$work/$1"; }; }
hasnt() { ! grep -q -- "$2" "$work/$1" || fail "$1: unexpected '$2'"; }
# 2. The glove's tty: stable name, group, mode, ModemManager off, systemd tag.
has glove '^DEVLINKS=.*/dev/graspd/cyberglove'
has glove "ttyUSB0: .*99-graspd.rules:[0-9]* GROUP $gid"
has glove 'ttyUSB0: .*99-graspd.rules:[0-9]* MODE 0660'
has glove '^ID_MM_DEVICE_IGNORE=1$'
has glove '^TAGS=.*:systemd:'
hasnt glove '/dev/graspd/exo'
# 3. The glove's raw USB node for libusb.
has glove_usb "GROUP $gid"
has glove_usb 'MODE 0660'
# 4. The exoskeleton adapter.
has exo '^DEVLINKS=.*/dev/graspd/exo'
has exo "ttyUSB1: .*GROUP $gid"
has exo '^ID_MM_DEVICE_IGNORE=1$'
# 5. An FTDI 0403:6001 with another serial is left alone: the rules never match the VID:PID alone.
hasnt other 'graspd/'
hasnt other 'ID_MM_DEVICE_IGNORE'
hasnt other '99-graspd.rules:[0-9]* GROUP'
hasnt other_usb '99-graspd.rules:[0-9]* GROUP'

if [ $failures -gt 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "udev rules: no diagnostics; glove, exo and an unrelated FTDI adapter behave as intended"

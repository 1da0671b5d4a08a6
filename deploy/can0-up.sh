#!/usr/bin/env bash
# Brings a SocketCAN interface up for hitch (docs/configuration.md, "Deployment").
#
#   can0-up.sh [IFACE [BITRATE]]   real bus: down, bitrate + restart-ms 100, txqueuelen 1000, up
#                                  (defaults: can0, 250000 bit/s, the ISO 11783 / J1939 rate)
#   can0-up.sh --vcan [IFACE]      desk test: load vcan, create IFACE (default vcan0), up
#   can0-up.sh --help
#
# Needs root (CAP_NET_ADMIN); hitch.service runs it as `ExecStartPre=+...`. Exits non-zero with a
# message when the interface does not exist, is not a CAN interface, or the kernel has no CAN.
set -euo pipefail

readonly PROG="${0##*/}"
readonly ARPHRD_CAN=280 # /sys/class/net/IFACE/type of a CAN interface

die() {
  echo "$PROG: error: $*" >&2
  exit 1
}

usage() {
  cat <<EOF
usage: $PROG [IFACE [BITRATE]]   bring a CAN interface up (defaults: can0 250000)
       $PROG --vcan [IFACE]      create and bring up a virtual CAN interface (default vcan0)
EOF
}

require_ip() {
  command -v ip >/dev/null 2>&1 || die "'ip' not found: install iproute2"
}

require_root() {
  [[ $EUID -eq 0 ]] || die "must run as root (configuring $1 needs CAP_NET_ADMIN)"
}

# True when the running kernel has the CAN protocol family (built in or as a loadable module).
kernel_has_can() {
  [[ -d /proc/net/can || -d /sys/module/can ]] && return 0
  command -v modprobe >/dev/null 2>&1 && modprobe -q can 2>/dev/null && return 0
  return 1
}

check_iface_name() {
  [[ $1 =~ ^[A-Za-z0-9_.-]{1,15}$ ]] || die "'$1' is not a network interface name"
}

# Fails with the most useful message when $1 is missing or not a CAN interface.
require_can_iface() {
  local iface=$1
  if [[ ! -e /sys/class/net/$iface ]]; then
    if ! kernel_has_can; then
      die "interface '$iface' does not exist and this kernel has no CAN support" \
        "(no /proc/net/can; CONFIG_CAN is off or the can module is missing)." \
        "Use a machine with SocketCAN, or hitch's udp:// or inproc transport."
    fi
    die "interface '$iface' does not exist: is the CAN adapter connected and its driver" \
      "loaded? ('ip -details link show' lists the interfaces)"
  fi
  local type
  type=$(<"/sys/class/net/$iface/type")
  [[ $type == "$ARPHRD_CAN" ]] || die "'$iface' is not a CAN interface (link type $type)"
}

bring_up_can() {
  local iface=$1 bitrate=$2
  if ! [[ $bitrate =~ ^[1-9][0-9]{4,6}$ ]] || ((bitrate > 1000000)); then
    die "bitrate '$bitrate' must be an integer in 10000..1000000 bit/s"
  fi
  check_iface_name "$iface"
  require_ip
  require_can_iface "$iface"
  require_root "$iface"
  ip link set "$iface" down
  # restart-ms: the controller leaves bus-off by itself after 100 ms (hitch reports bus-off and
  # goes to its safe state; recovery still needs an explicit re-engage).
  ip link set "$iface" type can bitrate "$bitrate" restart-ms 100
  ip link set "$iface" txqueuelen 1000
  ip link set "$iface" up
  echo "$PROG: $iface up at $bitrate bit/s"
}

bring_up_vcan() {
  local iface=$1
  check_iface_name "$iface"
  require_ip
  require_root "$iface"
  if [[ ! -e /sys/class/net/$iface ]]; then
    command -v modprobe >/dev/null 2>&1 || die "'modprobe' not found: install kmod"
    modprobe vcan 2>/dev/null ||
      die "cannot load the vcan module: this kernel has no virtual CAN (CONFIG_CAN_VCAN)"
    ip link add dev "$iface" type vcan ||
      die "cannot create $iface: the kernel refused 'ip link add dev $iface type vcan'"
  fi
  require_can_iface "$iface"
  ip link set "$iface" up
  echo "$PROG: $iface (virtual CAN) up"
}

main() {
  case "${1:-}" in
    -h | --help)
      usage
      ;;
    --vcan)
      (($# <= 2)) || die "too many arguments (usage: $PROG --vcan [IFACE])"
      bring_up_vcan "${2:-vcan0}"
      ;;
    -*)
      die "unknown option '$1' (see $PROG --help)"
      ;;
    *)
      (($# <= 2)) || die "too many arguments (usage: $PROG [IFACE [BITRATE]])"
      bring_up_can "${1:-can0}" "${2:-250000}"
      ;;
  esac
}

main "$@"

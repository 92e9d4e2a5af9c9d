#!/usr/bin/env bash
# Three "machines" on one Linux box, to try docs/deployment.md by hand: network namespaces
# es-card (10.77.0.1), es-host (10.77.0.2) and es-ctl (10.77.0.3), joined by a bridge in es-br.
# Root only. The CI test (tests/netns/multi_host.sh) builds the same network under names of
# its own, so the two never meet.
#
#   sudo examples/deployment/netns_lab.sh up
#   sudo ip netns exec es-host ./build/bin/edgestamp host examples/deployment/host.yaml
#   sudo examples/deployment/netns_lab.sh down
set -euo pipefail

declare -A address=([card]=10.77.0.1 [host]=10.77.0.2 [ctl]=10.77.0.3)

down() {
  # Deleting a namespace deletes its veth ends and their peers; a node still running in one
  # keeps it alive until it exits, so stop the nodes first.
  local ns
  for ns in es-card es-host es-ctl es-br; do ip netns del "$ns" 2>/dev/null || true; done
}

up() {
  down
  ip netns add es-br
  ip -n es-br link add br0 type bridge
  ip -n es-br link set br0 up
  local node
  for node in card host ctl; do
    ip netns add "es-$node"
    # Created straight in the two namespaces: nothing is added to the root namespace.
    ip link add eth0 netns "es-$node" type veth peer name "$node" netns es-br
    ip -n es-br link set "$node" master br0 up
    ip -n "es-$node" addr add "${address[$node]}/24" dev eth0
    ip -n "es-$node" link set eth0 up
    ip -n "es-$node" link set lo up
  done
  ip netns list
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  *) echo "usage: $0 up|down" >&2; exit 2 ;;
esac

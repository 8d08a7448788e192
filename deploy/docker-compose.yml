# The stack in containers: one service per process, all from the one image of deploy/Dockerfile,
# with the same topics and the same QoS profiles as on the host (deploy/dds/pkm-profiles.xml and
# deploy/config/ are mounted read-only, so they are the host's files), and a one-shot `demo`
# service that runs the demo circle against them and exits.
#
#   docker-compose -f deploy/docker-compose.yml up --build --exit-code-from demo   # the demo, exit 0
#   docker-compose -f deploy/docker-compose.yml up gateway estimator controller supervisor
#   PKM_DDS_DOMAIN=7 docker-compose -f deploy/docker-compose.yml up ...   # then on the host:
#   pkm status --domain 7
#
# Environment (of docker-compose):
#   PKM_DDS_DOMAIN        DDS domain of every container (default 0)
#   PKM_RIG_CONFIG        mechanism YAML, a file in PKM_CONFIG_DIR (default hkust-rig.yaml)
#   PKM_CONFIG_DIR        host directory mounted at /etc/pkm/config (default deploy/config; give
#                         an absolute path). A missing or wrong file: every service exits 1
#                         naming /etc/pkm/config/<file>
#   PKM_DISCOVERY_SERVER  Discovery Server list IP:PORT[;IP:PORT] for every container where
#                         multicast is absent (unset: multicast); `--profile discovery` also
#                         runs the server (entry PKM_DISCOVERY_SERVER_ID, default 0)
#   PKM_BASE_IMAGE        the image the build starts from (default debian:12; where there is no
#                         registry: deploy/scripts/base-image.sh makes pkm/debian:12-minbase)
#   PKM_DEMO_DURATION     seconds of the demo circle (default 3)
#
# Networking: host networking and the host's IPC namespace, for the builds too (build: network:
# host), so that the engine needs no bridge (dockerd --bridge=none --iptables=false works). With
# network_mode: host the participants see each other (and the host's pkm CLI) by plain multicast
# discovery, exactly as processes on the host do. pkm_participant talks UDP only, so that is all
# they need; ipc: host is kept so that a site profile that turns Fast DDS's shared memory back
# on (it is faster on paper, but a killed process can abort its peers: see the profiles file)
# still works, since that transport needs the host's /dev/shm.
#
# Real time: as `pkm launch sim`, the gateway, estimator and controller ask for SCHED_FIFO 80
# and the supervisor for 70, with memory locked. cap_add SYS_NICE and IPC_LOCK let a process use
# SCHED_FIFO and mlockall; there are no ulimits: raising RLIMIT_RTPRIO fails to start the
# container where the host's hard limit is 0. Where the engine refuses real-time scheduling,
# each service says so and runs with normal scheduling.
version: "3.8"

x-pkm-service: &pkm-service
  image: pkm:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    network: host
    args:
      BASE: "${PKM_BASE_IMAGE:-debian:12}"
  network_mode: host
  ipc: host
  init: true
  restart: "no"
  stop_signal: SIGINT
  stop_grace_period: 5s
  environment:
    PKM_DDS_DOMAIN: "${PKM_DDS_DOMAIN:-0}"
    PKM_DDS_PROFILES: /etc/pkm/pkm-profiles.xml
    PKM_CONFIG: "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}"
    PKM_DISCOVERY_SERVER:
    PKM_DISCOVERY_SERVER_ID:
    PKM_DEMO_DURATION:
  volumes:
    - ./dds/pkm-profiles.xml:/etc/pkm/pkm-profiles.xml:ro
    - ./dds/pkm-discovery-server.xml:/etc/pkm/pkm-discovery-server.xml:ro
    - "${PKM_CONFIG_DIR:-./config}:/etc/pkm/config:ro"
  cap_add: [SYS_NICE, IPC_LOCK]

services:
  gateway:
    <<: *pkm-service
    command: ["pkm-sim-gateway", "--config", "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  estimator:
    <<: *pkm-service
    command: ["pkm-estimator", "--config", "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  controller:
    <<: *pkm-service
    command: ["pkm-controller", "--config", "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  supervisor:
    <<: *pkm-service
    command: ["pkm-supervisor", "--config", "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "70"]

  # The operator: waits for the stack, enables, runs the circle, prints the report, exits.
  demo:
    <<: *pkm-service
    command: ["pkm-demo-circle"]
    depends_on: [gateway, estimator, controller, supervisor]
    cap_add: []

  # Fast DDS Discovery Server, for networks without multicast: --profile discovery.
  discovery:
    <<: *pkm-service
    command: ["pkm-discovery-server"]
    profiles: [discovery]
    cap_add: []

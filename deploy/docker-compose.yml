# The stack in containers: one service per process, all from the one image of deploy/Dockerfile,
# with the same topics and the same QoS profiles as on the host (deploy/dds/pkm-profiles.xml and
# the mechanism config are mounted read-only, so they are the host's files).
#
#   docker-compose -f deploy/docker-compose.yml up --build        # Ctrl-C stops it
#   PKM_DDS_DOMAIN=7 docker-compose -f deploy/docker-compose.yml up
#   pkm status --domain 7                                         # from the host
#
# Networking: host networking and the host's IPC namespace. With network_mode: host the
# participants see each other (and the host's pkm CLI) by plain multicast discovery, exactly as
# processes on the host do. pkm_participant talks UDP only, so that is all they need; ipc: host
# is kept so that a site profile that turns Fast DDS's shared memory back on (it is faster on
# paper, but a killed process can abort its peers: see the profiles file) still works, since
# that transport needs the host's /dev/shm.
#
# Real time: as `pkm launch sim`, the gateway, estimator and controller run at SCHED_FIFO 80
# and the supervisor at 70, with memory locked (SYS_NICE, IPC_LOCK, rtprio and memlock limits).
# Where the engine refuses them, each service says so and runs with normal scheduling.
version: "3.8"

x-pkm-service: &pkm-service
  image: pkm:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  network_mode: host
  ipc: host
  init: true
  restart: "no"
  stop_signal: SIGINT
  stop_grace_period: 5s
  environment:
    PKM_DDS_DOMAIN: "${PKM_DDS_DOMAIN:-0}"
    PKM_DDS_PROFILES: /etc/pkm/pkm-profiles.xml
  volumes:
    - ./dds/pkm-profiles.xml:/etc/pkm/pkm-profiles.xml:ro
    - ./config/hkust-rig.yaml:/etc/pkm/config.yaml:ro
  cap_add: [SYS_NICE, IPC_LOCK]
  ulimits:
    rtprio: 99
    memlock: -1

services:
  gateway:
    <<: *pkm-service
    command: ["pkm-sim-gateway", "--config", "/etc/pkm/config.yaml",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  estimator:
    <<: *pkm-service
    command: ["pkm-estimator", "--config", "/etc/pkm/config.yaml",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  controller:
    <<: *pkm-service
    command: ["pkm-controller", "--config", "/etc/pkm/config.yaml",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "80"]

  supervisor:
    <<: *pkm-service
    command: ["pkm-supervisor", "--config", "/etc/pkm/config.yaml",
              "--dds-profiles", "/etc/pkm/pkm-profiles.xml", "--rt-priority", "70"]

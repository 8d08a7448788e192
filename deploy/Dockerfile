# One image for every pkm process: docker-compose.yml runs one container per service from it.
#   docker-compose -f deploy/docker-compose.yml build      (from the repository's top)
#   docker run --rm --network host --ipc host pkm:latest pkm-estimator --config /etc/pkm/config.yaml
# The image holds the build toolchain too (deploy/scripts/setup.sh installs the -dev packages
# the build needs): a slimmer runtime stage is left for when image size matters.
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive
# setup.sh first, alone: its layer is cached until the package list changes.
COPY deploy/scripts/setup.sh /tmp/setup.sh
RUN /tmp/setup.sh && rm -rf /var/lib/apt/lists/* /tmp/setup.sh

# The sources only (not the developers' build-* directories of a working tree).
COPY CMakeLists.txt /src/
COPY idl /src/idl
COPY libs /src/libs
COPY services /src/services
COPY tests /src/tests
COPY bench /src/bench
COPY deploy /src/deploy
RUN /src/deploy/scripts/build.sh /build --target pkm_main_job -DPKM_BUILD_BENCH=OFF \
 && install -m 0755 /build/services/pkm/pkm /usr/local/bin/ \
 && find /build/services -maxdepth 2 -type f -name 'pkm-*' -perm -u+x \
        -exec install -m 0755 {} /usr/local/bin/ \; \
 && mkdir -p /etc/pkm \
 && cp /src/deploy/dds/pkm-profiles.xml /etc/pkm/pkm-profiles.xml \
 && cp /src/deploy/config/hkust-rig.yaml /etc/pkm/config.yaml

# Defaults every service and the pkm CLI read; docker-compose mounts the host's copies over
# these files, so QoS and the mechanism change without a rebuild.
ENV PKM_DDS_PROFILES=/etc/pkm/pkm-profiles.xml \
    PKM_CONFIG=/etc/pkm/config.yaml \
    PKM_DDS_DOMAIN=0
WORKDIR /var/lib/pkm

# Any service is the command: pkm-sim-gateway, pkm-estimator, pkm-controller, pkm-supervisor
# (each handles SIGINT / SIGTERM itself; compose adds an init for reaping), or the pkm CLI
# (`pkm launch sim` runs the whole stack in one container).
CMD ["pkm", "--help"]

# One image for every pkm process: docker-compose.yml runs one container per service from it.
#   docker-compose -f deploy/docker-compose.yml build           (from the repository's top)
#   docker run --rm --network host --ipc host pkm:latest pkm-estimator --config /etc/pkm/config.yaml
# Two stages: the build stage installs the toolchain (setup.sh --build), compiles only what the
# containers run (the libraries, the services and the pkm command line: no tests, no benchmarks)
# and installs it with `cmake --install --strip` into /stage; the image itself is the base, the
# runtime libraries (setup.sh --runtime) and that installed tree: no compilers, no -dev packages.
# deploy/Dockerfile.prebuilt is the same image from binaries built outside (the CI test).
# BASE: debian:12, or an image made offline (deploy/scripts/base-image.sh, PKM_BASE_IMAGE).
ARG BASE=debian:12

FROM ${BASE} AS build
ENV DEBIAN_FRONTEND=noninteractive
# setup.sh first, alone: its layer is cached until the package list changes.
COPY deploy/scripts/setup.sh /tmp/setup.sh
RUN /tmp/setup.sh --build && rm -rf /var/lib/apt/lists/*
# The sources the services need (deploy/.dockerignore keeps the rest out of the context).
COPY CMakeLists.txt /src/
COPY idl /src/idl
COPY libs /src/libs
COPY services /src/services
COPY deploy /src/deploy
RUN /src/deploy/scripts/build.sh /build -DPKM_BUILD_TESTS=OFF -DPKM_BUILD_BENCH=OFF \
 && DESTDIR=/stage cmake --install /build --prefix /usr/local --strip >/dev/null

# The runtime image: keep these lines as in deploy/Dockerfile.prebuilt.
FROM ${BASE}
ENV DEBIAN_FRONTEND=noninteractive
COPY deploy/scripts/setup.sh /tmp/setup.sh
RUN /tmp/setup.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/setup.sh
COPY --from=build /stage/ /
# Defaults every service and the pkm CLI read; docker-compose mounts the host's profiles over
# /etc/pkm/pkm-profiles.xml and deploy/config at /etc/pkm/config, so that QoS and the mechanism
# change without a rebuild.
ENV PKM_DDS_PROFILES=/etc/pkm/pkm-profiles.xml \
    PKM_CONFIG=/etc/pkm/config.yaml \
    PKM_DDS_DOMAIN=0
WORKDIR /var/lib/pkm
# Any service is the command: pkm-sim-gateway, pkm-estimator, pkm-controller, pkm-supervisor
# (each handles SIGINT / SIGTERM itself; compose adds an init for reaping), pkm-discovery-server,
# pkm-demo-circle, or the pkm CLI (`pkm launch sim` runs the whole stack in one container).
CMD ["pkm", "--help"]

# The secured variant of docker-compose.yml (DDS Security, deploy/security/README.md): the same
# services, each with PKM_SECURITY=/etc/pkm/security and the host's PKI mounted read-only there.
# Every service takes its role's identity (gateway, estimator, controller, supervisor), the demo
# 'operator'. Give it as a second file:
#
#   deploy/security/make-pki.sh /etc/pkm/security                  # on the host, once
#   PKM_SECURITY_DIR=/etc/pkm/security docker-compose -f deploy/docker-compose.yml \
#       -f deploy/docker-compose.security.yml up --build --exit-code-from demo
#
# Environment (of docker-compose), besides docker-compose.yml's:
#   PKM_SECURITY_DIR   host directory made by make-pki.sh (required; give an absolute path).
#                      Only identities/, the two CA certificates and the .p7s documents are
#                      read; keep ca-private/ off the rig (make-pki.sh prints where it is).
#
# Discovery: with security on, the participants discover over unicast to this host's ports
# (pkm_participant_secured in pkm-profiles.xml: Fast DDS 2.9.1 can leave a pair of secured
# participants unauthenticated with multicast discovery). network_mode: host makes that the
# host's loopback. Fast DDS 2.9.1 has no secure Discovery Server, so the `discovery` profile is
# not secured.
version: "3.8"

x-pkm-secured: &pkm-secured
  environment:
    PKM_SECURITY: /etc/pkm/security
  volumes:
    - "${PKM_SECURITY_DIR:?set PKM_SECURITY_DIR to a directory made by deploy/security/make-pki.sh}:/etc/pkm/security:ro"

services:
  gateway: *pkm-secured
  estimator: *pkm-secured
  controller: *pkm-secured
  supervisor: *pkm-secured
  demo: *pkm-secured

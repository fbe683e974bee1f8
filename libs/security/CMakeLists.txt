# DDS Security's files (docs/security.md): the two CAs, identities, governance and permissions,
# on OpenSSL's libcrypto (Debian's libssl-dev, the library Fast DDS's security plugins use), and
# the check of a folder before a participant uses it. No DDS here.
find_package(OpenSSL REQUIRED)
tentacle_cc_library(NAME security SRCS src/pki.cc src/folder.cc
  DEPS OpenSSL::Crypto tentacle::topic_catalog tentacle::textio)

tentacle_cc_test(NAME security_test SRCS test/pki_test.cc test/folder_test.cc
  DEPS tentacle::security LABELS unit)

# The identities of a launch manifest (tentaclectl security init --manifest): apart, so that the
# transport's tentacle::security stays free of protobuf.
tentacle_cc_library(NAME security_manifest SRCS src/manifest_grants.cc
  DEPS tentacle::security tentacle::config)
tentacle_cc_test(NAME security_manifest_test SRCS test/manifest_grants_test.cc
  DEPS tentacle::security_manifest LABELS unit)

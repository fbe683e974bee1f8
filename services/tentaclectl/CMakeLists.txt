tentacle_cc_binary(NAME tentaclectl SRCS tentaclectl_main.cc study_zones.cc
  DEPS tentacle::app tentacle::translate tentacle::security tentacle::security_manifest
       tentacle::config tentacle::experiment)

# common/: small helpers every folder may use (it depends on no other chicane folder): YAML
# loading and validation with file:line:key messages, and the process-wide Ipopt lock.
chicane_library(chicane_common
  SOURCES yaml_validation.cpp ipopt_lock.cpp
  DEPS yaml-cpp)

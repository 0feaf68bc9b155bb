# common/: small helpers every folder may use (it depends on no other chicane folder): the
# process-wide Ipopt lock.
chicane_library(chicane_common
  SOURCES ipopt_lock.cpp)

# The DDS types of both planes, generated at build time (cmake/RdipIdl.cmake).
rdip_idl(NAME health FILE health.idl FASTDDS CYCLONE)

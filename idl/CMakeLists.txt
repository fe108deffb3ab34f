# The DDS types of both planes, generated at build time (cmake/RdipIdl.cmake).
rdip_idl(NAME health FILE health.idl FASTDDS CYCLONE)
rdip_idl(NAME rt FILE rt.idl FASTDDS CYCLONE)
rdip_idl(NAME train FILE train.idl FASTDDS)

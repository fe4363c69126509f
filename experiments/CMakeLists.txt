# hexapose::experiments: simulated experiments that join the plant (hexapose::sim) with the
# controller (hexapose::fusion), e.g. the closed loop of issue 10.
hexapose_module(NAME experiments PUBLIC_LIBS hexapose::sim hexapose::fusion)
hexapose_install_module(experiments DEPENDS sim fusion)

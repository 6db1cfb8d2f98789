# Layers, each depending only on those above it in this list.
add_subdirectory(core)
add_subdirectory(risk)
add_subdirectory(data)
add_subdirectory(nn)
add_subdirectory(diffusion)
add_subdirectory(critic)
add_subdirectory(cli)

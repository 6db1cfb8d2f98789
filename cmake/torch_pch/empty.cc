// Compiled only to make the precompiled LibTorch header for libraries (see CMakeLists.txt).

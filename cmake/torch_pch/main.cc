// Linked only to make the precompiled LibTorch header for executables (see CMakeLists.txt).
int main() { return 0; }

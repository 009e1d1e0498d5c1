# CMake toolchain file: Windows x86-64 binaries from Debian's MinGW-w64 cross compilers
# (g++-mingw-w64-x86-64-win32: the win32 thread model, so that nothing needs winpthread).
#   cmake -S . -B _build/win64 -DCMAKE_TOOLCHAIN_FILE=build/cmake/mingw-w64-x86_64.cmake
# Used for the win64 FMU binaries (DESIGN §12), for CVODE built by build/setup.sh and for the
# test harness that runs them under Wine.
set(CMAKE_SYSTEM_NAME Windows)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(_ff_mingw x86_64-w64-mingw32)
set(CMAKE_C_COMPILER ${_ff_mingw}-gcc-win32)
set(CMAKE_CXX_COMPILER ${_ff_mingw}-g++-win32)
set(CMAKE_RC_COMPILER ${_ff_mingw}-windres)
# Libraries and headers of the target only; programs (python, the compilers) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${_ff_mingw})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The runtime of the compiler linked in: binaries import only Windows system DLLs.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static -static-libgcc -static-libstdc++")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-static -static-libgcc -static-libstdc++")

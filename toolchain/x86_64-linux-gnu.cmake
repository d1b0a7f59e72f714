# Native x86-64 toolchain pinned to Debian 12's g++ 12 (the x86 processing box and CI).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(CMAKE_C_COMPILER x86_64-linux-gnu-gcc-12)
set(CMAKE_CXX_COMPILER x86_64-linux-gnu-g++-12)

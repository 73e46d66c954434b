# Project-wide warning and sanitizer flags, applied through the skinlaser_options interface target.
add_library(skinlaser_options INTERFACE)
add_library(skinlaser::options ALIAS skinlaser_options)
target_compile_options(skinlaser_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wno-missing-field-initializers)
if(LASER_WERROR)
  target_compile_options(skinlaser_options INTERFACE -Werror)
endif()
if(LASER_SANITIZE)
  target_compile_options(skinlaser_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(skinlaser_options INTERFACE -fsanitize=address,undefined)
  # Under AddressSanitizer Eigen switches to its own aligned allocator (an offset stored before each
  # block), while the PCL libraries, built without it, use malloc directly: a point cloud one side
  # allocates and the other frees would then be freed wrongly. ASan's malloc is 16-byte aligned on x86-64,
  # as glibc's, so both sides keep malloc.
  target_compile_definitions(skinlaser_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

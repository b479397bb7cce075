# The `squall` command line as a user meets it: what it prints and its exit status.
function(squall_cli_test name rc expect)
  cmake_parse_arguments(ARG "" "ABSENT" "ARGS;ENV" ${ARGN})
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:squall>;${ARG_ARGS}" "-DENV=${ARG_ENV}"
                   "-DABSENT=${ARG_ABSENT}"
                   -DRC=${rc} "-DEXPECT=${expect}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS "cli")
endfunction()

squall_cli_test(unknown_backend nonzero "unknown backend 'metal'; built in: [a-z0-9, ]+"
                ARGS conformance --backend metal)
squall_cli_test(no_subcommand nonzero "A subcommand is required")
if(SQUALL_VULKAN)
  squall_cli_test(devices_lists_vulkan zero "vulkan:\n  available:   yes\n  device:"
                  ARGS devices)
  # No ICD: the loader finds no driver, and squall says so and what to do. (The exit status is
  # 0 when another backend is available.)
  squall_cli_test(devices_without_vulkan_driver any "available:   no: no Vulkan ICD found.*VK_ICD_FILENAMES"
                  ARGS devices ENV VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json)
  squall_cli_test(conformance_table zero "vulkan: [0-9]+ passed, 0 failed"
                  ARGS conformance --backend vulkan --case clear_)
endif()
if(SQUALL_OPENGL)
  squall_cli_test(devices_lists_gl_platforms zero "opengl \\(platform osmesa\\):\n  available:   yes.*opengl \\(platform egl\\):\n  available:   yes"
                  ARGS devices)
  squall_cli_test(conformance_on_egl zero "OpenGL 4.5 core \\(EGL [a-z]+\\)\\), validation on.*opengl: [0-9]+ passed, 0 failed"
                  ARGS conformance --backend opengl --platform egl --case clear_)
endif()
if(SQUALL_VULKAN)
  squall_cli_test(unknown_platform nonzero "backend 'vulkan' has no platform 'egl' \\(it has no choice of platform\\)"
                  ARGS conformance --backend vulkan --platform egl)
endif()

# The frame: `squall render`, `squall tiers`, `squall bench`, and their bad input. A command that
# fails leaves no output file behind (ABSENT).
set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${out})
squall_cli_test(render_png zero "render.png: scene \"harbour town\" at 10.00 h, tier next-gen"
                ARGS render --size 160x90 --out ${out}/render.png)
# No options but the size: the default scene to out/frame.png (the folder is made).
squall_cli_test(render_default_output zero "out/frame.png: scene \"harbour town\" at 10.00 h, tier next-gen"
                ARGS render --size 96x54)
file(REMOVE_RECURSE ${CMAKE_CURRENT_BINARY_DIR}/made)
squall_cli_test(render_makes_the_folder zero "made/by/render/frame.png: scene"
                ARGS render --size 96x54 --out ${CMAKE_CURRENT_BINARY_DIR}/made/by/render/frame.png)
squall_cli_test(render_exr zero "render.exr: scene \"harbour town\" at 17.50 h, tier current-gen"
                ARGS render --size 160x90 --tier current-gen --time 17.5 --out ${out}/render.exr)
squall_cli_test(tiers_list zero "current-gen +The console generation.*\nnext-gen +.*\(inherits current-gen\)"
                ARGS tiers)
squall_cli_test(bench_json zero "gbuffer.*total.*wrote .*bench.json"
                ARGS bench --tier current-gen --size 64x36 --frames 1 --json ${out}/bench.json)
squall_cli_test(render_zero_size nonzero "render size 0x90 has a zero side"
                ARGS render --size 0x90 --out ${out}/zero.png ABSENT ${out}/zero.png)
squall_cli_test(render_malformed_size nonzero "--size \"wide\": expected WIDTHxHEIGHT"
                ARGS render --size wide --out ${out}/wide.png ABSENT ${out}/wide.png)
squall_cli_test(render_size_beyond_limits nonzero "render size 100000x10 is beyond the device's largest 2D texture"
                ARGS render --size 100000x10 --out ${out}/huge.png ABSENT ${out}/huge.png)
squall_cli_test(render_time_out_of_range nonzero "--time 25[.0-9]* is outside \\[0, 24\\] hours"
                ARGS render --time 25 --out ${out}/late.png ABSENT ${out}/late.png)
squall_cli_test(render_unknown_extension nonzero "--out .*frame.xyz: squall writes .png \\(the tone-mapped frame\\) or .exr \\(linear radiance\\), not \".xyz\""
                ARGS render --out ${out}/frame.xyz)
squall_cli_test(render_missing_scene nonzero "/nonexistent/town.toml"
                ARGS render --scene /nonexistent/town.toml --out ${out}/missing.png ABSENT ${out}/missing.png)
squall_cli_test(render_unknown_tier nonzero "ultra-gen"
                ARGS render --tier ultra-gen --out ${out}/ultra.png ABSENT ${out}/ultra.png)
squall_cli_test(render_set_out_of_range nonzero "--set shadow.size.*outside"
                ARGS render --set shadow.size=70000 --out ${out}/set.png ABSENT ${out}/set.png)
squall_cli_test(render_rain zero "rain.png: scene \"harbour town\""
                ARGS render --size 160x90 --rain 0.7 --frames 3 --out ${out}/rain.png)
squall_cli_test(render_rain_out_of_range nonzero "--rain 2 is outside \\[0, 1\\]"
                ARGS render --rain 2 --out ${out}/rain2.png ABSENT ${out}/rain2.png)
# A small frame and a rain frame on the cpu backend (label cpu as well): the TSan stage's frames
# (build.sh), with its worker pool, parallel tiles and the rain's compute under ThreadSanitizer.
# 512^2 shadow cascades instead of next-gen's 4096^2 keep them to seconds under TSan.
if(SQUALL_CPU)
  squall_cli_test(render_cpu_frame zero "cpu-frame.png: scene \"harbour town\" at 10.00 h, tier next-gen, cpu"
                  ARGS render --backend cpu --size 96x54 --set shadow.size=512 --out ${out}/cpu-frame.png)
  squall_cli_test(render_cpu_rain_frames zero "cpu-rain.png: scene \"harbour town\".*, 2 frames"
                  ARGS render --backend cpu --size 96x54 --rain 1 --frames 2 --set shadow.size=512 --out ${out}/cpu-rain.png)
  set_tests_properties(cli.render_cpu_frame cli.render_cpu_rain_frames PROPERTIES LABELS "cli;cpu")
  # The whole next-gen frame with rain (gbuffer, wet surfaces and ripples, shadows, SAO and its
  # temporal pass, world AO, lighting, SSR, fog, tone mapping: the technique passes the lane
  # emitter takes) on the scalar path and 8 and 16 lanes wide: the same bits (linear EXR).
  add_test(NAME cpu.frame_lanes_match_scalar
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:squall>;render;--backend;cpu;--size;96x54;--rain;1;--frames;2;--set;shadow.size=512;--out"
                   -DOUT=${out} -DNAME=cpu-lanes "-DRUNS=SQUALL_CPU_LANES=1;SQUALL_CPU_LANES=8;SQUALL_CPU_LANES=16"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/same_frames.cmake)
  set_tests_properties(cpu.frame_lanes_match_scalar PROPERTIES LABELS "cli;cpu")
endif()
if(SQUALL_VULKAN)
  squall_cli_test(bench_rain_draw zero "vulkan +9000 +[0-9.]+ +[0-9.]+ +[0-9.]+"
                  ARGS bench --backend vulkan --rain-draw 9000 --frames 1 --size 64x36)
endif()
if(SQUALL_OPENGL)
  # GL 3.3 has no compute: the rain is left out, and said so.
  squall_cli_test(render_rain_without_compute zero "note: rain: the device lacks compute"
                  ARGS render --backend opengl33 --size 64x36 --rain 1 --out ${out}/rain33.png)
  # GL 3.3 has no storage buffers: next-gen's instanced rain falls back to the geometry shader.
  squall_cli_test(tiers_show_fallback zero "rain.draw +geometry-shader +fallback +device lacks storageBuffers"
                  ARGS tiers show next-gen --backend opengl33)
endif()

# What the render tests wrote, read back: size, storage, and the same pixels as the frame
# rendered in the test through the library (written_images_test.cpp).
set_tests_properties(cli.render_png cli.render_exr cli.render_default_output PROPERTIES FIXTURES_SETUP cli_images)
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(squall_cli_image_tests written_images_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_cli_image_tests PRIVATE squall::techniques squall_test_support GTest::gtest_main)
target_compile_definitions(squall_cli_image_tests PRIVATE SQUALL_CLI_OUT_DIR="${out}")
gtest_discover_tests(squall_cli_image_tests TEST_PREFIX "cli." PROPERTIES LABELS cli FIXTURES_REQUIRED cli_images
                     DISCOVERY_TIMEOUT 60)

# `squall report` (label report): one sweep at a tiny size on the first backend built in, then
# the JSON's structure and the ground truth's zero error against itself (check_report.cmake);
# bad input fails before anything runs and writes nothing.
list(GET SQUALL_CONFORMANCE_BACKENDS 0 report_backend)
add_test(NAME report.lighting_resolution
         COMMAND ${CMAKE_COMMAND} -E env $<TARGET_FILE:squall> report --backend ${report_backend}
                 --sweep lighting.resolution --size 48x27 --frames 1 --out ${out}/report)
add_test(NAME report.json_is_complete COMMAND ${CMAKE_COMMAND} -DREPORT=${out}/report/report.json
                                              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_report.cmake)
add_test(NAME report.check_rejects_a_truth_with_error
         COMMAND ${CMAKE_COMMAND} -DREPORT=${out}/report/report.json -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_report.cmake
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_report_negative.cmake)
set_tests_properties(report.lighting_resolution PROPERTIES FIXTURES_SETUP report_json LABELS report)
set_tests_properties(report.json_is_complete report.check_rejects_a_truth_with_error PROPERTIES FIXTURES_REQUIRED report_json
                     LABELS report)
squall_cli_test(report_unknown_sweep nonzero "--sweep shadow.nothing: no such sweep; the modules declare .*lighting.resolution"
                ARGS report --sweep shadow.nothing --out ${out}/bad-report ABSENT ${out}/bad-report/report.json)
squall_cli_test(report_unknown_backend nonzero "--backend metal: unknown backend"
                ARGS report --backend metal --out ${out}/bad-report ABSENT ${out}/bad-report/report.json)
squall_cli_test(report_unwritable_folder nonzero "--out /proc/squall-report: cannot write there"
                ARGS report --sweep lighting.resolution --out /proc/squall-report)
set_tests_properties(cli.report_unknown_sweep cli.report_unknown_backend cli.report_unwritable_folder PROPERTIES LABELS "cli;report")
# Without gnuplot (an empty PATH), the report still writes its JSON and page, and says why.
squall_cli_test(report_without_gnuplot zero "gnuplot is not installed \\(Debian: gnuplot-nox\\): no plots"
                ARGS report --backend ${report_backend} --sweep lighting.resolution --size 32x18 --frames 1
                     --out ${out}/report-no-plots ENV PATH=)
set_tests_properties(cli.report_without_gnuplot PROPERTIES LABELS "cli;report")
if(SQUALL_CPU AND NOT report_backend STREQUAL "cpu")
  add_test(NAME report.a_failure_half_way_is_recorded
           COMMAND ${CMAKE_COMMAND} -DSQUALL=$<TARGET_FILE:squall> -DFIRST=${report_backend} -DOUT=${out}/report-half-way
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/report_half_way.cmake)
  set_tests_properties(report.a_failure_half_way_is_recorded PROPERTIES LABELS report)
endif()

# `squall amber` (README, "An outside suite"): per file passed / failed with the EXPECT's line,
# values and largest difference / skipped naming why / error naming file and line; a closing
# count per backend; exit status 1 when any file failed or erred.
set(amber_dir ${CMAKE_SOURCE_DIR}/tests/amber)
file(GLOB amber_scripts CONFIGURE_DEPENDS ${amber_dir}/scripts/*.amber)
if(SQUALL_VULKAN)
  squall_cli_test(amber_passes zero "  passed   [^\n]*amber-draw_rect.amber\nvulkan: 1 passed, 0 failed, 0 skipped"
                  ARGS amber ${amber_dir}/scripts/amber-draw_rect.amber --backend vulkan)
  squall_cli_test(amber_failure_exits_nonzero nonzero "  failed   [^\n]*image_off_by_one.amber\n[^\n]*image_off_by_one.amber:37: EXPECT failed: [^\n]*\n *pixel \\(0, 0\\) is \\(255, 0, 0, 255\\), expected \\(255, 0, 0, 254\\)[^\n]*largest difference 1 \\(of 255\\)\nvulkan: 0 passed, 1 failed, 0 skipped"
                  ARGS amber ${amber_dir}/controls/image_off_by_one.amber --backend vulkan)
  squall_cli_test(amber_malformed_is_an_error nonzero "  error    [^\n]*unknown_command.amber\n[^\n]*unknown_command.amber:5: unknown command 'DRAW_EVERYTHING'\nvulkan: 0 passed, 1 failed, 0 skipped"
                  ARGS amber ${amber_dir}/malformed/unknown_command.amber --backend vulkan)
  squall_cli_test(amber_missing_file nonzero "/nonexistent/x.amber: cannot open the file"
                  ARGS amber /nonexistent/x.amber --backend vulkan)
endif()
if(SQUALL_OPENGL)
  # The GL backends on the other context platform (the ctest amber tests run on OSMesa, the default).
  squall_cli_test(amber_scripts_on_egl_opengl zero "opengl \\(llvmpipe[^\n]*EGL[^\n]*\n.*opengl: 20 passed, 0 failed, 0 skipped"
                  ARGS amber ${amber_scripts} --backend opengl --platform egl)
  squall_cli_test(amber_scripts_on_egl_opengl33 zero "opengl33 \\(llvmpipe[^\n]*EGL[^\n]*\n.*opengl33: 16 passed, 0 failed, 4 skipped"
                  ARGS amber ${amber_scripts} --backend opengl33 --platform egl)
  squall_cli_test(amber_skip_names_the_capability zero "  skipped  [^\n]*amber-compute_mat2x2.amber\n[^\n]*amber-compute_mat2x2.amber:64: RUN of a compute pipeline: this device has no compute \\(Capabilities::compute\\)\nopengl33: 0 passed, 0 failed, 1 skipped"
                  ARGS amber ${amber_dir}/scripts/amber-compute_mat2x2.amber --backend opengl33)
endif()

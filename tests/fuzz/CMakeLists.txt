# libFuzzer targets (FF_FUZZ=ON, clang): fuzz_scene, fuzz_csv, fuzz_checkpoint. Run: tools/fuzz.
foreach(t scene csv checkpoint)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE FF_FUZZ_ENTRY=fuzz_${t})
  target_link_libraries(fuzz_${t} PRIVATE ffcore)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()

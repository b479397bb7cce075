// An error inside an included file must be reported at this file and line.
vec4 helper() {
  return undefined_name;
}

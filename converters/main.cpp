#include <cstdio>
int main() { std::puts("volio: the command line arrives next"); return 0; }

/* Writes a read-only CSR with no trap handler installed: the simulator reports the fault. */
__attribute__((noinline)) void write_hartid(void) {
  __asm__ volatile("nop\n csrw mhartid, zero");
}

int main(void) {
  write_hartid();
  return 0;
}

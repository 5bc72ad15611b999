/* Per-PC instruction counts inside the agents' ticks, a TCG plugin for QEMU 7.2 (plugin API
 * version 1; Debian's qemu-system-arm loads plugins but ships none). Declares the few API entry
 * points it uses, so it builds without QEMU's headers or glib:
 *
 *   gcc -O2 -shared -fPIC -o libpcprof.so pcprof.c
 *
 * Arguments (-plugin ./libpcprof.so,out=FILE,tick0=ADDR,tick1=ADDR,callerlo=ADDR,callerhi=ADDR):
 * counting runs from the entry of tick function 0 or 1 (bank 0 / 1) until an instruction of the
 * caller's range [callerlo, callerhi) runs again, i.e. over the tick's whole call tree and
 * nothing else. callee=ADDR (up to 16): calls of the function at ADDR are counted per call site
 * (the last instruction of the block before it), in banks 4 / 5. first=N,last=M: the per-PC
 * banks count only the ticks (calls) N..=M of each function, to profile single ticks. At exit
 * FILE gets a line "calls N0 N1" (the ticks the banks count) and "bank pc count" lines; FILE.ticks gets "bank call instructions" per call.
 * Counts assume a translation block runs to its end (no interrupts in the replay image). */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
typedef void (*tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*udata_cb_t)(qemu_plugin_id_t id, void *userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb, vcpu_udata_cb_t cb,
                                          enum qemu_plugin_cb_flags flags, void *userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, udata_cb_t cb, void *userdata);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

#define SPAN (1u << 22) /* code below 4 MiB, in 2-byte granules */
#define MAXCALLS 200000
#define NBANKS 6
static uint64_t *bank[NBANKS];
static int cur = -1;
static uint64_t tick_pc[2] = {UINT64_MAX, UINT64_MAX};
static uint64_t caller_lo, caller_hi;
static uint64_t calls[2];
static uint32_t *per_call[2];
static uint64_t callee[16];
static int ncallee;
static uint32_t last_pc;
static uint64_t first_call = 0, last_call = UINT64_MAX;
static const char *out = "pcprof.txt";

struct tbinfo {
    size_t n;
    uint32_t pc[];
};

static void exec_cb(unsigned int vcpu, void *ud) {
    struct tbinfo *t = ud;
    (void)vcpu;
    if (t->n == 0) return;
    if (cur == 0 || cur == 1)
        for (int k = 0; k < ncallee; k++)
            if (t->pc[0] == callee[k] && last_pc < SPAN) bank[4 + cur][last_pc >> 1]++;
    for (size_t i = 0; i < t->n; i++) {
        uint32_t pc = t->pc[i];
        for (int k = 0; k < 2; k++)
            if (pc == tick_pc[k]) {
                cur = k;
                calls[k]++;
            }
        if (pc >= caller_lo && pc < caller_hi) cur = -1;
        if (cur >= 0) {
            uint64_t c = calls[cur] - 1;
            if (pc < SPAN && c >= first_call && c <= last_call) bank[cur][pc >> 1]++;
            if (calls[cur] - 1 < MAXCALLS) per_call[cur][calls[cur] - 1]++;
        }
    }
    last_pc = t->pc[t->n - 1];
}

static void trans_cb(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    struct tbinfo *t = malloc(sizeof *t + n * sizeof(uint32_t));
    if (!t) return;
    t->n = n;
    for (size_t i = 0; i < n; i++)
        t->pc[i] = (uint32_t)qemu_plugin_insn_vaddr(qemu_plugin_tb_get_insn(tb, i));
    qemu_plugin_register_vcpu_tb_exec_cb(tb, exec_cb, QEMU_PLUGIN_CB_NO_REGS, t);
}

static void at_exit(qemu_plugin_id_t id, void *ud) {
    (void)id;
    (void)ud;
    FILE *f = fopen(out, "w");
    if (!f) return;
    uint64_t counted[2];
    for (int k = 0; k < 2; k++) {
        uint64_t hi = calls[k] <= last_call ? calls[k] : last_call + 1;
        counted[k] = hi > first_call ? hi - first_call : 0;
    }
    fprintf(f, "calls %llu %llu\n", (unsigned long long)counted[0], (unsigned long long)counted[1]);
    for (int b = 0; b < NBANKS; b++)
        for (uint32_t i = 0; i < SPAN / 2; i++)
            if (bank[b][i])
                fprintf(f, "%d %#x %llu\n", b, i << 1, (unsigned long long)bank[b][i]);
    fclose(f);
    char path[4096];
    snprintf(path, sizeof path, "%s.ticks", out);
    f = fopen(path, "w");
    if (!f) return;
    for (int k = 0; k < 2; k++)
        for (uint64_t c = 0; c < calls[k] && c < MAXCALLS; c++)
            fprintf(f, "%d %llu %u\n", k, (unsigned long long)c, per_call[k][c]);
    fclose(f);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id,
                                                               const void *info, int argc,
                                                               char **argv) {
    (void)info;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strncmp(a, "out=", 4)) out = a + 4;
        else if (!strncmp(a, "tick0=", 6)) tick_pc[0] = strtoull(a + 6, NULL, 0) & ~1ull;
        else if (!strncmp(a, "tick1=", 6)) tick_pc[1] = strtoull(a + 6, NULL, 0) & ~1ull;
        else if (!strncmp(a, "callerlo=", 9)) caller_lo = strtoull(a + 9, NULL, 0);
        else if (!strncmp(a, "callerhi=", 9)) caller_hi = strtoull(a + 9, NULL, 0);
        else if (!strncmp(a, "first=", 6)) first_call = strtoull(a + 6, NULL, 0);
        else if (!strncmp(a, "last=", 5)) last_call = strtoull(a + 5, NULL, 0);
        else if (!strncmp(a, "callee=", 7) && ncallee < 16)
            callee[ncallee++] = strtoull(a + 7, NULL, 0) & ~1ull;
    }
    for (int b = 0; b < NBANKS; b++) {
        bank[b] = calloc(SPAN / 2, sizeof(uint64_t));
        if (!bank[b]) return -1;
    }
    for (int k = 0; k < 2; k++) {
        per_call[k] = calloc(MAXCALLS, sizeof(uint32_t));
        if (!per_call[k]) return -1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, trans_cb);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}

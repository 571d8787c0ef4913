/* exec.c - the serial fallback of qc_exec. */
#include "exec.h"

void qc_exec_run(const qc_exec *exec, size_t n, size_t grain, qc_task_fn fn, void *arg)
{
    if (n == 0)
        return;
    if (exec && exec->parallel_for) {
        exec->parallel_for(exec->ctx, n, grain ? grain : 1, fn, arg);
        return;
    }
    fn(arg, 0, n);
}

int qc_exec_cancelled(const qc_exec *exec)
{
    return exec && exec->cancelled && exec->cancelled(exec->cancel_ctx);
}

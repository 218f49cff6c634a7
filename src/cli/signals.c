/*
 * signals.c - what a signal does to a run: the signals that end a process
 * by default (SIGHUP, SIGINT, SIGQUIT, SIGPIPE, SIGALRM, SIGTERM, SIGUSR1,
 * SIGUSR2, SIGXCPU, SIGXFSZ: a terminal, a pipe, a batch scheduler's
 * preemption or time limit) still end it, with the status a shell reports
 * as 128 + the signal, but first the handler removes the named temporary
 * files of the run's output set (output.h), so nothing is left behind and
 * no existing output is touched.  The handler is async-signal-safe: it
 * calls amcik_outset_cleanup() (unlink only), resets the disposition and
 * raises the signal again, so the process dies of it as a parent expects.
 * A signal ignored when amcik starts (nohup, a background job) stays
 * ignored.
 */
#include "cli.h"

#include <signal.h>
#include <string.h>

static amcik_outset *volatile watched;

static void on_signal(int sig)
{
    amcik_outset *set = watched;
    if (set)
        amcik_outset_cleanup(set);
    signal(sig, SIG_DFL);
    raise(sig);
}

void cli_signals_install(void)
{
    static const int ends[] = {SIGHUP, SIGINT,  SIGQUIT, SIGPIPE, SIGALRM,
                               SIGTERM, SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ};
    for (size_t i = 0; i < sizeof ends / sizeof ends[0]; i++) {
        struct sigaction old, sa;
        if (sigaction(ends[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigfillset(&sa.sa_mask);
        sigaction(ends[i], &sa, NULL);
    }
}

void cli_signals_watch(amcik_outset *set)
{
    watched = set;
}

# Tables, figures and the report are cheap: on a cluster they run on the submit host.
localrules:
    effort_table,
    figures,
    latex_table,
    reproduction_report,


rule effort_table:
    """min / max / sum of squares per input, computed with pandas from the MCAP logs."""
    input:
        **unsaturated_logs(),
    output:
        csv=report(
            f"{RESULTS}/effort.csv", caption="../report/effort.rst", category="Tables", labels={"artifact": "effort.csv"}
        ),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/effort-table.log",
    script:
        "../scripts/effort_table.py"


rule figures:
    """Fig. 1 (task, tubes, trajectories, inputs) and Fig. 2 (effort comparison)."""
    input:
        tubes=expand(f"{RESULTS}/tubes/{{method}}.json", method=tube_names()),
        certificates=expand(f"{RESULTS}/certificates/{{method}}.json", method=tube_names()),
        logs=list(all_logs().values()),
    output:
        fig1_pdf=f"{FIGURES}/fig1.pdf",
        fig1_png=report(
            f"{FIGURES}/fig1.png", caption="../report/fig1.rst", category="Figures", labels={"artifact": "Fig. 1"}
        ),
        fig2_pdf=f"{FIGURES}/fig2.pdf",
        fig2_png=report(
            f"{FIGURES}/fig2.png", caption="../report/fig2.rst", category="Figures", labels={"artifact": "Fig. 2"}
        ),
    params:
        methods=METHODS,
        tube_names=tube_names(),
        log_labels=list(all_logs()),
        u_max=ACTUATOR_U_MAX,
        task=sections("task"),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/figures.log",
    script:
        "../scripts/figures.py"


rule animation:
    """A GIF of the subject's run: tube box, robot and obstacles where they are at t."""
    input:
        log=f"{RESULTS}/logs/{SUBJECT}.mcap",
    output:
        gif=f"{FIGURES}/animation.gif",
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/animation.log",
    script:
        "../scripts/animation.py"


rule foxglove_layout:
    """A Foxglove layout beside the logs: the 3-D scene with the robot's trail, u against
    +-u_max, e against +-1 and y in the tube (stt.logs.foxglove_layout)."""
    output:
        layout=f"{RESULTS}/logs/foxglove_layout.json",
    params:
        u_max=ACTUATOR_U_MAX,
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/foxglove-layout.log",
    script:
        "../scripts/foxglove_layout.py"


rule latex_table:
    """The paper's Table (booktabs) from effort.csv."""
    input:
        csv=f"{RESULTS}/effort.csv",
    output:
        tex=report(
            f"{FIGURES}/table.tex", caption="../report/table.rst", category="Tables", labels={"artifact": "Table"}
        ),
    params:
        methods=METHODS,
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/latex-table.log",
    script:
        "../scripts/latex_table.py"


rule reproduction_report:
    """Every published number beside ours, and the status of each claim."""
    input:
        effort=f"{RESULTS}/effort.csv",
        limit=f"{RESULTS}/effort_limit.json",
        **({"replay": f"{RESULTS}/replay.csv"} if PLANAR else {}),
        # Studies that need the subject (or the studied method) are absent with `methods: [das]`.
        **({"robustness": f"{RESULTS}/robustness.csv"} if robustness_artifacts() else {}),
        **(
            {"claim_variants": f"{RESULTS}/claim_robustness.csv", "claim_summary": f"{RESULTS}/claim_robustness_summary.json"}
            if claim_robustness_artifacts()
            else {}
        ),
        certificates=expand(f"{RESULTS}/certificates/{{method}}.json", method=METHODS),
        tubes=expand(f"{RESULTS}/tubes/{{method}}.json", method=METHODS),
        reference=config["reference"],
        # The sufficient tube beside the paper's reading (docs/design.md section 15).
        **(
            {
                "sufficient_tube": f"{RESULTS}/tubes/{SUBJECT}-sound.json",
                "sufficient_certificate": f"{RESULTS}/certificates/{SUBJECT}-sound.json",
                "sufficient_log": f"{RESULTS}/logs/{SUBJECT}-sound.mcap",
                "sufficient_saturated_log": f"{RESULTS}/logs/{SUBJECT}-sound-saturated.mcap",
                "saturated_log": f"{RESULTS}/logs/{SUBJECT}-saturated.mcap",
            }
            if VARIANTS
            else {}
        ),
    output:
        md=report(
            f"{FIGURES}/reproduction.md",
            caption="../report/reproduction.rst",
            category="Tables",
            labels={"artifact": "reproduction report"},
        ),
    params:
        methods=METHODS,
        comparison={"subject": COMPARISON.subject, "baselines": list(COMPARISON.baselines)},
        u_max=ACTUATOR_U_MAX,
        label=f"run `{RUN}`",
        simulation=sections("simulation")["simulation"],
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/reproduction-report.log",
    script:
        "../scripts/reproduction_report.py"

from gaitfit.cli import main

raise SystemExit(main())

"""Reports rendered from blocks (Markdown and HTML): the base report, the studies', the loading tests'."""

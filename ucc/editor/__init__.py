"""Editor support for ``.uc``, generated from the grammar and the ISA table
(docs/editors.md): the words of the language (:mod:`.vocabulary`), the formatter
(:mod:`.fmt`, ``ucc fmt``), the Pygments lexer (:mod:`.highlight`), the TextMate grammar
(:mod:`.textmate`), and the language server (:mod:`.symbols`, :mod:`.lsp`, ``ucc lsp``).
Pygments and pygls are imported only by the modules that need them."""

"""A non-modal window showing one help text (HTML)."""
from __future__ import annotations

from PySide6.QtWidgets import QDialog, QPushButton, QTextBrowser, QVBoxLayout


class HelpWindow(QDialog):
    def __init__(self, parent, title: str, html: str):
        super().__init__(parent)
        self.setModal(False)
        self.setWindowTitle(f"{title} — Virtual Muscle Muscles")
        self.resize(720, 560)
        lay = QVBoxLayout(self)
        self.browser = QTextBrowser()
        self.browser.setOpenExternalLinks(True)
        self.browser.setHtml(html)
        lay.addWidget(self.browser, 1)
        close = QPushButton("Close")
        close.clicked.connect(self.close)
        lay.addWidget(close)

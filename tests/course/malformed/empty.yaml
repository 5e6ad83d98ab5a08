# malformed: no content at all
